"""The live 3D view (``hlrobot view``): the robot from its model, its references, the executed
path and the obstacles, drawn in the browser with viser and fed from the bus.

Layer: above ``app`` and ``bus`` (it is a tool, like echo and record), below ``cli``.
:mod:`~hlrobot.view.feed` parses what arrives (strictly, boundedly: the bus is untrusted),
:mod:`~hlrobot.view.robot_shapes` places the robot's collision capsules by forward kinematics,
:mod:`~hlrobot.view.scene` draws a snapshot with viser, :mod:`~hlrobot.view.live_view` runs it.
"""
