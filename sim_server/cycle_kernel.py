"""The emulator's physics cycle in compiled code (``sim_server._cycle_kernel``), wired to MuJoCo.

One FRI cycle of the emulator is ``substeps`` MuJoCo steps with the KRC's servo law and limit
monitor at each, then M(q), g(q), the flange Jacobian and pose for the measurement. The
Python definition of that work (:mod:`sim_server.control_laws`, ``KrcController.servo_torque``
and ``monitor``, ``ArmPhysics.prepare``) stays the reference; ``physics_kernel: python`` runs it,
and the tests hold the two to the same trajectories. Profiled on the 2-vCPU VM, the Python form
spent ~57 us a cycle where MuJoCo itself needs ~6 us: per-call overhead of numpy on 7-vectors.

The kernel calls MuJoCo's C functions (``mj_step1``, ``mj_step2``, ``mj_mulM``, ``mj_jacSite``,
``mj_jacSubtreeCom``) through addresses looked up in the ``libmujoco`` the Python bindings
loaded, on the bindings' own ``mjModel``/``mjData``, and reads or writes the state only through
numpy views of ``mjData`` (whose memory lives as long as the ``MjData``). So it needs no MuJoCo
headers and follows whatever MuJoCo version is installed, as long as those five signatures hold
(they have since MuJoCo 2.x).

g(q) comes from the robot's centre-of-mass Jacobian (``-m J_com^T gravity``), the same model
quantity Pinocchio's ``computeGeneralizedGravity`` returns (the measurement tests compare both).
"""

from __future__ import annotations

import ctypes
import glob
import os
from typing import TYPE_CHECKING

import mujoco
import numpy as np

from drivers.fri.constants import ControlStrategy

if TYPE_CHECKING:
    from drivers.fri.codec import MeasurementView
    from sim_server.krc_controller import KrcController
    from sim_server.physics import ArmPhysics

try:
    from sim_server import _cycle_kernel
except ImportError as exc:  # pragma: no cover - a broken install
    _cycle_kernel = None
    _IMPORT_ERROR = str(exc)
else:
    _IMPORT_ERROR = ""

LAW_HOLD, LAW_JOINT_POSITION, LAW_JOINT_IMPEDANCE, LAW_CARTESIAN_IMPEDANCE = 0, 1, 2, 3
LAW_OF_STRATEGY = {
    ControlStrategy.JOINT_POSITION: LAW_JOINT_POSITION,
    ControlStrategy.JOINT_IMPEDANCE: LAW_JOINT_IMPEDANCE,
    ControlStrategy.CARTESIAN_IMPEDANCE: LAW_CARTESIAN_IMPEDANCE,
}
_FUNCTIONS = ("mj_step1", "mj_step2", "mj_mulM", "mj_jacSite", "mj_jacSubtreeCom")


class KernelUnavailableError(RuntimeError):
    """The compiled kernel cannot be used (not built, or a MuJoCo library that cannot be found)."""


def available() -> bool:
    return _cycle_kernel is not None


def _mujoco_function_addresses() -> list[int]:
    """Addresses of the kernel's MuJoCo functions in the library the bindings loaded."""
    here = os.path.dirname(mujoco.__file__)
    libs = sorted(glob.glob(os.path.join(here, "libmujoco.so*")) + glob.glob(os.path.join(here, "libmujoco*.dylib")))
    if not libs:
        raise KernelUnavailableError(f"no libmujoco next to the mujoco bindings in {here}; use physics_kernel: python")
    lib = ctypes.CDLL(libs[0])  # already loaded by the bindings: the same handle, the same globals
    return [ctypes.cast(getattr(lib, name), ctypes.c_void_p).value for name in _FUNCTIONS]


def law_code(krc: "KrcController") -> int:
    """The kernel's law for the KRC's current mode: the strategy's in CMD; outside CMD its braking
    ramp (tracked like a joint position setpoint), then its hold."""
    if krc.commanding:
        return LAW_OF_STRATEGY[krc.strategy]
    return LAW_JOINT_POSITION if krc.braking else LAW_HOLD


def build_cycle_kernel(physics: "ArmPhysics", krc: "KrcController", measurement: "MeasurementView"):
    """A kernel bound to ``physics`` (its MuJoCo state and snapshot), ``krc`` (its setpoints) and
    the ``measurement`` datagram it writes the arm fields of.

    All three keep their arrays for their lifetime and update them in place, so the kernel reads
    the KRC's current setpoints and writes the snapshot the measurement is built from.
    """
    if _cycle_kernel is None:
        raise KernelUnavailableError(f"the compiled emulator kernel is not built ({_IMPORT_ERROR}); reinstall (pip install -e .) or use physics_kernel: python")
    m, d, s, cfg = physics.model, physics.data, physics.snapshot, physics.cfg
    if m.nv != _cycle_kernel.NJ or m.nq != _cycle_kernel.NJ:
        raise KernelUnavailableError(f"the compiled kernel is built for {_cycle_kernel.NJ} joints, the model has nq={m.nq}, nv={m.nv}")
    first_link = m.body(physics.description.joints[0].link.name).id
    arrays = {
        "qpos": d.qpos, "qvel": d.qvel, "qacc": d.qacc, "qfrc_bias": d.qfrc_bias, "ctrl": d.ctrl,
        "site_xpos": d.site_xpos[physics.flange_site], "site_xmat": d.site_xmat[physics.flange_site],
        "R_bw": np.ascontiguousarray(physics.R_bw), "p_wb": np.ascontiguousarray(physics.p_wb),
        "tau_max": np.array(krc.tau_max, dtype=float), "qd_stop": np.array(krc.qd_stop, dtype=float),
        "trip_lo": np.array(krc.q_trip_min, dtype=float), "trip_hi": np.array(krc.q_trip_max, dtype=float),
        "inv_qd_max": 1.0 / np.asarray(krc.qd_max, dtype=float), "gravity": np.array(m.opt.gravity, dtype=float),
        "hold_q": krc.hold_q, "cyc_start": krc._cyc_start, "cyc_step": krc._cyc_step, "target_q": krc.target_q,
        "k_j": krc.k_j, "d_j": krc.d_j, "tau_add": krc.tau_add, "T_des": krc.T_des, "k_c": krc.k_c, "d_c": krc.d_c,
        "ft_add": krc.ft_add,
        "q_min": np.array(physics.q_min, dtype=float), "q_max": np.array(physics.q_max, dtype=float), "tau_applied": physics.applied_tau,
        "sp_q": krc.sp_q, "cmd_lo": krc._lo, "cmd_hi": krc._hi, "cmd_block": krc._block, "last_delta": krc._last_delta,
        "M": s.M, "g": s.g, "J": s.J, "T": s.T, "trip": krc.trip_buffer,
    }
    v = measurement
    wire = {
        "msr_jnt_pos": v.msr_jnt_pos, "msr_cart_pos": v.msr_cart_pos, "msr_jnt_trq": v.msr_jnt_trq, "jacobian": v.jacobian,
        "mass_matrix": v.mass_matrix, "gravity": v.gravity, "cmd_jnt_pos_fri_offset": v.cmd_jnt_pos_fri_offset,
    }
    from sim_server.control_laws import LAMBDA_INV_FLOOR

    return _cycle_kernel.CycleKernel(
        (m, d, arrays, wire, v.buffer), m._address, d._address, *_mujoco_function_addresses(), arrays, wire,
        physics.flange_site, first_link, float(m.body_subtreemass[first_link]),
        krc.omega, krc.zeta, physics.dt, krc.cycle_s, float(cfg.cart_nullspace_damping_nms_rad), LAMBDA_INV_FLOOR,
        int(cfg.dynamics_compensation == "gravity_coriolis"), physics.substeps,
    )
