"""Validation of the human arm model, used by its tests and by tools/fit_human_arm.py, not by
hlrobot itself: Table I's mapping checked task by task (:mod:`table1_check`), the UE-ADL marker
recordings aligned with their joint angles (:mod:`ue_adl_markers`), and the model's fingertip
against the recorded one on held-out trials (:mod:`hand_path_check`).

Import with ``tools/`` on ``sys.path`` (tools/fit_human_arm.py runs from there; the tests add it).
"""
