/* The emulated KRC's physics cycle in C: MuJoCo substeps with the KRC's servo laws.
 *
 * Why C: one FRI cycle is two MuJoCo steps (~3 us each) plus the servo law and the limit
 * monitor at every step, then M, g, the flange Jacobian and pose for the measurement. In
 * Python each of those is a handful of numpy calls on 7-vectors, and the per-call cost
 * (~1 us) made the cycle 20x the cost of MuJoCo itself (profile in the commit message).
 * The laws are the same as the Python reference in sim_server/control_laws.py and
 * KrcController.servo_torque / monitor, which stay the definition; tests compare the two.
 *
 * No MuJoCo header is needed: the kernel calls five long-stable MuJoCo C functions through
 * pointers that Python looks up in the libmujoco the bindings loaded (ctypes), and reads and
 * writes mjData only through numpy views (qpos, qvel, ...) whose memory lives as long as the
 * MjData. Every array is checked for length and C-contiguity at construction.
 *
 * All vectors are 7 joints; matrices row-major. Frames: J and T in the robot base frame.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <string.h>

#include "small_linalg.h"

#define N 7
/* the command's floats (cmd.jntPos .. cmd.cartDamping) and where each field starts in them */
#define CMD_REALS 58
static const int FIELD_START[9] = {0, 7, 19, 26, 32, 39, 46, 52, 58}; /* jntPos cartPos addJntTrq addTcpFT jntStiff jntDamp cartStiff cartDamp */

typedef void (*fn_md)(const void *m, void *d);
typedef void (*fn_mulM)(const void *m, const void *d, double *res, const double *vec);
typedef void (*fn_jacSite)(const void *m, const void *d, double *jacp, double *jacr, int site);
typedef void (*fn_jacSubtreeCom)(const void *m, void *d, double *jacp, int body);

/* The laws (KrcController's strategies and its own hold). */
enum { LAW_HOLD = 0, LAW_JOINT_POSITION = 1, LAW_JOINT_IMPEDANCE = 2, LAW_CARTESIAN_IMPEDANCE = 3 };

/* Named arrays: name, length, writable. Order = the index used below. */
enum {
    A_QPOS, A_QVEL, A_QACC, A_BIAS, A_CTRL, A_SITE_XPOS, A_SITE_XMAT,            /* MuJoCo views */
    A_R_BW, A_P_WB, A_TAU_MAX, A_QD_STOP, A_TRIP_LO, A_TRIP_HI, A_INV_QD_MAX,    /* constants */
    A_GRAVITY,
    A_HOLD_Q, A_CYC_START, A_CYC_STEP, A_TARGET_Q, A_K_J, A_D_J, A_TAU_ADD,       /* setpoints */
    A_T_DES, A_K_C, A_D_C, A_FT_ADD,
    A_Q_MIN, A_Q_MAX, A_TAU_APPLIED, A_SP_Q, A_CMD_LO, A_CMD_HI,
    A_M, A_G, A_J, A_T, A_TRIP, A_CMD_BLOCK, A_LAST_DELTA,                         /* outputs */
    A_COUNT
};
/* float32 views into the measurement datagram (written by write_measurement) */
enum { W_MSR_JNT_POS, W_MSR_CART_POS, W_MSR_JNT_TRQ, W_JACOBIAN, W_MASS_MATRIX, W_GRAVITY, W_JNT_POS_OFFSET, W_COUNT };
static const struct { const char *name; Py_ssize_t len; } WIRE[W_COUNT] = {
    {"msr_jnt_pos", N}, {"msr_cart_pos", 12}, {"msr_jnt_trq", N}, {"jacobian", 6 * N}, {"mass_matrix", N * N}, {"gravity", N},
    {"cmd_jnt_pos_fri_offset", N},
};
static const struct { const char *name; Py_ssize_t len; int writable; } ARRAYS[A_COUNT] = {
    {"qpos", N, 1}, {"qvel", N, 1}, {"qacc", N, 0}, {"qfrc_bias", N, 0}, {"ctrl", N, 1},
    {"site_xpos", 3, 0}, {"site_xmat", 9, 0},
    {"R_bw", 9, 0}, {"p_wb", 3, 0}, {"tau_max", N, 0}, {"qd_stop", N, 0}, {"trip_lo", N, 0},
    {"trip_hi", N, 0}, {"inv_qd_max", N, 0}, {"gravity", 3, 0},
    {"hold_q", N, 0}, {"cyc_start", N, 0}, {"cyc_step", N, 0}, {"target_q", N, 0},
    {"k_j", N, 0}, {"d_j", N, 0}, {"tau_add", N, 0},
    {"T_des", 16, 0}, {"k_c", 6, 0}, {"d_c", 6, 0}, {"ft_add", 6, 0},
    {"q_min", N, 0}, {"q_max", N, 0}, {"tau_applied", N, 0}, {"sp_q", N, 0}, {"cmd_lo", CMD_REALS, 0}, {"cmd_hi", CMD_REALS, 0},
    {"M", N * N, 1}, {"g", N, 1}, {"J", 6 * N, 1}, {"T", 16, 1}, {"trip", 3 * N, 1}, {"cmd_block", CMD_REALS, 1},
    {"last_delta", N, 1},
};

typedef struct {
    PyObject_HEAD
    const void *m;
    void *d;
    fn_md step1, step2;
    fn_mulM mulM;
    fn_jacSite jacSite;
    fn_jacSubtreeCom jacSubtreeCom;
    int site, body;
    double robot_mass, omega, zeta, dt, cycle_s, null_damping, lambda_floor;
    int fdyn_coriolis; /* f_dyn = g + C qd (1) or g (0) */
    int substeps;
    Py_buffer buf[A_COUNT + W_COUNT];
    double *a[A_COUNT];
    float *w[W_COUNT];
    int nbuf;
    PyObject *keep; /* the MjModel and MjData objects: alive as long as the kernel */
    int prepared;   /* mj_step1 ran at the current state; M, g valid */
    int kin_ready;  /* J, T valid at the current state */
    double jac6[6 * N];
} Kernel;

/* ---- the state snapshot -------------------------------------------------------------------- */

/* mj_step1 (once per state), then M(q) (armature included) and g(q). */
static void prepare_dynamics(Kernel *K) {
    if (K->prepared) return;
    K->step1(K->m, K->d);
    double e[N], col[N];
    double *M = K->a[A_M];
    for (int j = 0; j < N; j++) {
        memset(e, 0, sizeof e);
        e[j] = 1.0;
        K->mulM(K->m, K->d, col, e);
        for (int i = 0; i < N; i++) M[i * N + j] = col[i];
    }
    /* g(q) = -m_robot Jc^T gravity, Jc the Jacobian of the robot's centre of mass (the subtree
     * of its first moving body): the torque that holds the arm still at q */
    double jc[3 * N];
    K->jacSubtreeCom(K->m, K->d, jc, K->body);
    const double *gv = K->a[A_GRAVITY];
    double *g = K->a[A_G];
    for (int j = 0; j < N; j++) g[j] = -K->robot_mass * (jc[j] * gv[0] + jc[N + j] * gv[1] + jc[2 * N + j] * gv[2]);
    K->prepared = 1;
    K->kin_ready = 0;
}

/* Flange Jacobian [v; w] and pose in the base frame (after prepare_dynamics). */
static void prepare_kinematics(Kernel *K) {
    if (K->kin_ready) return;
    double *jac = K->jac6;
    K->jacSite(K->m, K->d, jac, jac + 3 * N, K->site);
    const double *R = K->a[A_R_BW], *pw = K->a[A_P_WB], *xp = K->a[A_SITE_XPOS], *xm = K->a[A_SITE_XMAT];
    double *J = K->a[A_J], *T = K->a[A_T];
    for (int h = 0; h < 2; h++)
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < N; j++) {
                const double *src = jac + h * 3 * N;
                J[(h * 3 + i) * N + j] = R[i * 3] * src[j] + R[i * 3 + 1] * src[N + j] + R[i * 3 + 2] * src[2 * N + j];
            }
    double dp[3] = {xp[0] - pw[0], xp[1] - pw[1], xp[2] - pw[2]};
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++) T[i * 4 + j] = R[i * 3] * xm[j] + R[i * 3 + 1] * xm[3 + j] + R[i * 3 + 2] * xm[6 + j];
        T[i * 4 + 3] = R[i * 3] * dp[0] + R[i * 3 + 1] * dp[1] + R[i * 3 + 2] * dp[2];
    }
    T[12] = T[13] = T[14] = 0.0;
    T[15] = 1.0;
    K->kin_ready = 1;
}

/* ---- the laws (see sim_server/control_laws.py for their definition) ---------------------- */

static void joint_position_torque(Kernel *K, const double *q_des, const double *qd_des, double *tau) {
    const double *q = K->a[A_QPOS], *qd = K->a[A_QVEL], *M = K->a[A_M], *bias = K->a[A_BIAS];
    double w = K->omega, acc[N];
    for (int j = 0; j < N; j++) acc[j] = w * w * (q_des[j] - q[j]) + 2.0 * K->zeta * w * (qd_des[j] - qd[j]);
    for (int i = 0; i < N; i++) {
        double s = 0.0;
        for (int j = 0; j < N; j++) s += M[i * N + j] * acc[j];
        tau[i] = s + bias[i];
    }
}

static const double *f_dyn(Kernel *K) { return K->fdyn_coriolis ? K->a[A_BIAS] : K->a[A_G]; }

static void joint_impedance_torque(Kernel *K, double *tau) {
    const double *q = K->a[A_QPOS], *qd = K->a[A_QVEL], *M = K->a[A_M], *qdes = K->a[A_TARGET_Q];
    const double *k = K->a[A_K_J], *dn = K->a[A_D_J], *add = K->a[A_TAU_ADD], *f = f_dyn(K);
    for (int j = 0; j < N; j++)
        tau[j] = (qdes[j] - q[j]) * k[j] - 2.0 * dn[j] * sqrt((k[j] > 0.0 ? k[j] : 0.0) * M[j * N + j]) * qd[j] + f[j] + add[j];
}

static const int KUKA_TO_XYZ[6] = {0, 1, 2, 5, 4, 3}; /* also FRI [F; Tz Ty Tx] -> [F; Tx Ty Tz] */

static int cartesian_impedance_torque(Kernel *K, double *tau) {
    const double *qd = K->a[A_QVEL], *M = K->a[A_M], *J = K->a[A_J], *T = K->a[A_T], *Td = K->a[A_T_DES];
    const double *kc = K->a[A_K_C], *dc = K->a[A_D_C], *ft = K->a[A_FT_ADD], *f = f_dyn(K);
    double L[N * N], MinvJT[N * 6], Linv[36], w[6], V[36], Lam[36];
    memcpy(L, M, sizeof L);
    if (cholesky(L, N) != 0) return -1;
    for (int r = 0; r < 6; r++) { /* column r of M^-1 J^T = M^-1 (row r of J) */
        double x[N];
        for (int j = 0; j < N; j++) x[j] = J[r * N + j];
        chol_solve(L, N, x);
        for (int j = 0; j < N; j++) MinvJT[j * 6 + r] = x[j];
    }
    for (int i = 0; i < 6; i++)
        for (int j = 0; j < 6; j++) {
            double s = 0.0;
            for (int k = 0; k < N; k++) s += J[i * N + k] * MinvJT[k * 6 + j];
            Linv[i * 6 + j] = s;
        }
    for (int i = 0; i < 6; i++) /* symmetric part, as the reference's eigh(0.5 (A + A^T)) */
        for (int j = i + 1; j < 6; j++) Linv[i * 6 + j] = Linv[j * 6 + i] = 0.5 * (Linv[i * 6 + j] + Linv[j * 6 + i]);
    jacobi6(Linv, w, V);
    for (int i = 0; i < 6; i++) w[i] = 1.0 / (w[i] > K->lambda_floor ? w[i] : K->lambda_floor);
    for (int i = 0; i < 6; i++)
        for (int j = 0; j < 6; j++) {
            double s = 0.0;
            for (int k = 0; k < 6; k++) s += V[i * 6 + k] * w[k] * V[j * 6 + k];
            Lam[i * 6 + j] = s;
        }
    double e[6], v[6], F[6], Rerr[9];
    for (int i = 0; i < 3; i++) e[i] = Td[i * 4 + 3] - T[i * 4 + 3];
    for (int i = 0; i < 3; i++) /* R_des R^T */
        for (int j = 0; j < 3; j++) Rerr[i * 3 + j] = Td[i * 4] * T[j * 4] + Td[i * 4 + 1] * T[j * 4 + 1] + Td[i * 4 + 2] * T[j * 4 + 2];
    log_so3(Rerr, e + 3);
    for (int i = 0; i < 6; i++) {
        double s = 0.0;
        for (int j = 0; j < N; j++) s += J[i * N + j] * qd[j];
        v[i] = s;
    }
    for (int i = 0; i < 6; i++) {
        double Ki = kc[KUKA_TO_XYZ[i]], di = dc[KUKA_TO_XYZ[i]], lii = Lam[i * 6 + i];
        double D = 2.0 * di * sqrt((Ki > 0.0 ? Ki : 0.0) * (lii > 0.0 ? lii : 0.0));
        F[i] = Ki * e[i] - D * v[i] + ft[KUKA_TO_XYZ[i]];
    }
    for (int j = 0; j < N; j++) {
        double s = 0.0;
        for (int i = 0; i < 6; i++) s += J[i * N + j] * F[i];
        tau[j] = s;
    }
    if (K->null_damping > 0.0) {
        /* N^T tau0 = tau0 - J^T Lambda (M^-1 J^T)^T tau0 with tau0 = -b qd */
        double tau0[N], y[6], z[6];
        for (int j = 0; j < N; j++) tau0[j] = -K->null_damping * qd[j];
        for (int r = 0; r < 6; r++) {
            double s = 0.0;
            for (int j = 0; j < N; j++) s += MinvJT[j * 6 + r] * tau0[j];
            y[r] = s;
        }
        for (int i = 0; i < 6; i++) {
            double s = 0.0;
            for (int k = 0; k < 6; k++) s += Lam[i * 6 + k] * y[k];
            z[i] = s;
        }
        for (int j = 0; j < N; j++) {
            double s = 0.0;
            for (int i = 0; i < 6; i++) s += J[i * N + j] * z[i];
            tau[j] += tau0[j] - s;
        }
    }
    for (int j = 0; j < N; j++) tau[j] += f[j];
    return 0;
}

/* ---- Python API ---------------------------------------------------------------------------- */

static void Kernel_dealloc(Kernel *K) {
    for (int i = 0; i < K->nbuf; i++) PyBuffer_Release(&K->buf[i]);
    Py_XDECREF(K->keep);
    Py_TYPE(K)->tp_free((PyObject *)K);
}

static int take_array(Kernel *K, PyObject *arrays, int idx) {
    PyObject *obj = PyDict_GetItemString(arrays, ARRAYS[idx].name); /* borrowed */
    if (obj == NULL) {
        PyErr_Format(PyExc_KeyError, "CycleKernel: array %s is missing", ARRAYS[idx].name);
        return -1;
    }
    int flags = PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (ARRAYS[idx].writable ? PyBUF_WRITABLE : 0);
    if (PyObject_GetBuffer(obj, &K->buf[idx], flags) != 0) return -1;
    K->nbuf = idx + 1;
    Py_buffer *b = &K->buf[idx];
    if (b->itemsize != sizeof(double) || b->format == NULL || strcmp(b->format, "d") != 0 || b->len != ARRAYS[idx].len * (Py_ssize_t)sizeof(double)) {
        PyErr_Format(PyExc_ValueError, "CycleKernel: array %s must be %zd contiguous float64, got %zd bytes of format %s",
                     ARRAYS[idx].name, ARRAYS[idx].len, b->len, b->format ? b->format : "?");
        return -1;
    }
    K->a[idx] = (double *)b->buf;
    return 0;
}

static int take_wire(Kernel *K, PyObject *wire, int idx) {
    PyObject *obj = PyDict_GetItemString(wire, WIRE[idx].name); /* borrowed */
    if (obj == NULL) {
        PyErr_Format(PyExc_KeyError, "CycleKernel: measurement field %s is missing", WIRE[idx].name);
        return -1;
    }
    Py_buffer *b = &K->buf[A_COUNT + idx];
    if (PyObject_GetBuffer(obj, b, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | PyBUF_WRITABLE) != 0) return -1;
    K->nbuf = A_COUNT + idx + 1;
    if (b->itemsize != sizeof(float) || b->format == NULL || strchr("f", b->format[strlen(b->format) - 1]) == NULL
        || b->len != WIRE[idx].len * (Py_ssize_t)sizeof(float)) {
        PyErr_Format(PyExc_ValueError, "CycleKernel: measurement field %s must be %zd contiguous float32, got %zd bytes of format %s",
                     WIRE[idx].name, WIRE[idx].len, b->len, b->format ? b->format : "?");
        return -1;
    }
    K->w[idx] = (float *)b->buf;
    return 0;
}

static PyObject *Kernel_new(PyTypeObject *type, PyObject *args, PyObject *kwds) {
    (void)kwds;
    PyObject *keep, *arrays, *wire;
    unsigned long long m, d, f1, f2, f3, f4, f5;
    Kernel *K = (Kernel *)type->tp_alloc(type, 0);
    if (K == NULL) return NULL;
    if (!PyArg_ParseTuple(args, "OKKKKKKKO!O!iidddddddii", &keep, &m, &d, &f1, &f2, &f3, &f4, &f5, &PyDict_Type, &arrays, &PyDict_Type, &wire,
                          &K->site, &K->body, &K->robot_mass, &K->omega, &K->zeta, &K->dt, &K->cycle_s, &K->null_damping,
                          &K->lambda_floor, &K->fdyn_coriolis, &K->substeps)) {
        Py_DECREF(K);
        return NULL;
    }
    if (!m || !d || !f1 || !f2 || !f3 || !f4 || !f5 || K->substeps < 1) {
        Py_DECREF(K);
        PyErr_SetString(PyExc_ValueError, "CycleKernel: null model, data or function address, or substeps < 1");
        return NULL;
    }
    K->keep = keep;
    Py_INCREF(keep);
    K->m = (const void *)(uintptr_t)m;
    K->d = (void *)(uintptr_t)d;
    K->step1 = (fn_md)(uintptr_t)f1;
    K->step2 = (fn_md)(uintptr_t)f2;
    K->mulM = (fn_mulM)(uintptr_t)f3;
    K->jacSite = (fn_jacSite)(uintptr_t)f4;
    K->jacSubtreeCom = (fn_jacSubtreeCom)(uintptr_t)f5;
    for (int i = 0; i < A_COUNT; i++) {
        if (take_array(K, arrays, i) != 0) {
            Py_DECREF(K);
            return NULL;
        }
    }
    for (int i = 0; i < W_COUNT; i++) {
        if (take_wire(K, wire, i) != 0) {
            Py_DECREF(K);
            return NULL;
        }
    }
    return (PyObject *)K;
}

static PyObject *Kernel_prepare(Kernel *K, PyObject *const *args, Py_ssize_t nargs) {
    int kin = nargs > 0 ? PyObject_IsTrue(args[0]) : 1;
    if (kin < 0) return NULL;
    prepare_dynamics(K);
    if (kin) prepare_kinematics(K);
    Py_RETURN_NONE;
}

static PyObject *Kernel_invalidate(Kernel *K, PyObject *unused) {
    (void)unused;
    K->prepared = K->kin_ready = 0;
    Py_RETURN_NONE;
}

/* run(law, check_limits) -> (saturated_steps, saturation_mask, max_velocity_ratio, trip_joint, finite,
 *                            hard_stop_margin, max_abs_qd)
 *
 * One FRI cycle: ``substeps`` times (prepare, servo torque, saturation, ctrl, mj_step2, monitor),
 * the last torque stays in ``ctrl``. The state is left after mj_step2 (not prepared): the
 * caller reads the contacts, then calls ``prepare``. trip_joint is -1 unless check_limits and
 * a joint left its trip band or its velocity one step ahead reached qd_stop; ``trip`` then holds
 * [q, qd, |qd + qacc dt|] of that step. At the end: whether q and qd are finite, the smallest
 * distance of a joint to its hard stop [rad] and the largest joint speed [rad/s]. */
static PyObject *Kernel_run(Kernel *K, PyObject *const *args, Py_ssize_t nargs) {
    if (nargs != 2) {
        PyErr_SetString(PyExc_TypeError, "run(law, check_limits) takes 2 arguments");
        return NULL;
    }
    long law = PyLong_AsLong(args[0]);
    if (law == -1 && PyErr_Occurred()) return NULL;
    int check = PyObject_IsTrue(args[1]);
    if (check < 0) return NULL;
    if (law < LAW_HOLD || law > LAW_CARTESIAN_IMPEDANCE) {
        PyErr_Format(PyExc_ValueError, "run: unknown law %ld (0 hold, 1 joint position, 2 joint impedance, 3 Cartesian impedance)", law);
        return NULL;
    }
    double *q = K->a[A_QPOS], *qd = K->a[A_QVEL], *qacc = K->a[A_QACC], *ctrl = K->a[A_CTRL];
    const double *tmax = K->a[A_TAU_MAX], *stop = K->a[A_QD_STOP], *lo = K->a[A_TRIP_LO], *hi = K->a[A_TRIP_HI];
    const double *inv_qd_max = K->a[A_INV_QD_MAX];
    double tau[N], qdes[N], qd_des[N], zeros[N] = {0};
    int sat_steps = 0, sat_mask = 0, trip_joint = -1, trip_pos = 0;
    double vmax = 0.0;
    for (int s = 0; s < K->substeps; s++) {
        prepare_dynamics(K);
        if (law == LAW_HOLD) {
            joint_position_torque(K, K->a[A_HOLD_Q], zeros, tau);
        } else if (law == LAW_JOINT_POSITION) {
            double a = (double)(s + 1) / K->substeps;
            const double *c0 = K->a[A_CYC_START], *st = K->a[A_CYC_STEP];
            for (int j = 0; j < N; j++) {
                qdes[j] = st[j] * a + c0[j];
                qd_des[j] = st[j] / K->cycle_s;
            }
            joint_position_torque(K, qdes, qd_des, tau);
        } else if (law == LAW_JOINT_IMPEDANCE) {
            joint_impedance_torque(K, tau);
        } else {
            prepare_kinematics(K);
            if (cartesian_impedance_torque(K, tau) != 0) {
                PyErr_SetString(PyExc_ArithmeticError, "run: the mass matrix is not positive definite (the physics diverged)");
                return NULL;
            }
        }
        int mask = 0;
        for (int j = 0; j < N; j++) {
            if (tau[j] > tmax[j]) { tau[j] = tmax[j]; mask |= 1 << j; }
            else if (tau[j] < -tmax[j]) { tau[j] = -tmax[j]; mask |= 1 << j; }
        }
        if (mask) { sat_steps++; sat_mask |= mask; }
        memcpy(ctrl, tau, sizeof tau);
        K->step2(K->m, K->d);
        K->prepared = K->kin_ready = 0;
        for (int j = 0; j < N; j++) {
            double r = fabs(qd[j]) * inv_qd_max[j];
            if (r > vmax) vmax = r;
        }
        if (check && trip_joint < 0) {
            for (int j = 0; j < N; j++) {
                double ahead = fabs(qacc[j] * K->dt + qd[j]);
                int out = q[j] < lo[j] || q[j] > hi[j];
                if (ahead > stop[j] || out) {
                    double *tr = K->a[A_TRIP];
                    int pos_j = -1;
                    for (int i = 0; i < N; i++) {
                        tr[i] = q[i];
                        tr[N + i] = qd[i];
                        tr[2 * N + i] = fabs(qacc[i] * K->dt + qd[i]);
                        if (pos_j < 0 && (q[i] < lo[i] || q[i] > hi[i])) pos_j = i;
                    }
                    /* a position beyond the band names the joint first (as KrcController does) */
                    if (pos_j >= 0) { trip_joint = pos_j; trip_pos = 1; }
                    else {
                        for (int i = 0; i < N; i++) if (tr[2 * N + i] > stop[i]) { trip_joint = i; break; }
                        if (trip_joint < 0) trip_joint = j;
                    }
                    break;
                }
            }
        }
    }
    (void)trip_pos;
    int finite = 1;
    double margin = INFINITY, qd_abs = 0.0;
    const double *qmin = K->a[A_Q_MIN], *qmax = K->a[A_Q_MAX];
    for (int j = 0; j < N; j++) {
        if (!isfinite(q[j]) || !isfinite(qd[j])) finite = 0;
        double mj = q[j] - qmin[j], mh = qmax[j] - q[j];
        if (mh < mj) mj = mh;
        if (mj < margin) margin = mj;
        if (fabs(qd[j]) > qd_abs) qd_abs = fabs(qd[j]);
    }
    return Py_BuildValue("(iidiNdd)", sat_steps, sat_mask, vmax, trip_joint, PyBool_FromLong(finite), margin, qd_abs);
}

/* write_measurement(offset_source): prepare the current state (with kinematics) and write the
 * arm fields of the measurement in float32: msrJntPos, msrCartPos (3 x 4), msrJntTrq
 * (= tau_applied), jacobian (rows X Y Z RZ RY RX), massMatrix, gravity; and cmdJntPosFriOffset
 * = the FRI setpoint minus hold_q: 0 none (zeros), 1 sp_q (joint position), 2 target_q. */
static PyObject *Kernel_write_measurement(Kernel *K, PyObject *const *args, Py_ssize_t nargs) {
    long src = nargs > 0 ? PyLong_AsLong(args[0]) : 0;
    if (src == -1 && PyErr_Occurred()) return NULL;
    const double *sp = src == 1 ? K->a[A_SP_Q] : src == 2 ? K->a[A_TARGET_Q] : NULL, *hold = K->a[A_HOLD_Q];
    for (int j = 0; j < N; j++) K->w[W_JNT_POS_OFFSET][j] = sp ? (float)(sp[j] - hold[j]) : 0.0f;
    prepare_dynamics(K);
    prepare_kinematics(K);
    const double *q = K->a[A_QPOS], *T = K->a[A_T], *J = K->a[A_J], *M = K->a[A_M], *g = K->a[A_G], *tau = K->a[A_TAU_APPLIED];
    static const int ROWS[6] = {0, 1, 2, 5, 4, 3};
    for (int j = 0; j < N; j++) {
        K->w[W_MSR_JNT_POS][j] = (float)q[j];
        K->w[W_MSR_JNT_TRQ][j] = (float)tau[j];
        K->w[W_GRAVITY][j] = (float)g[j];
    }
    for (int i = 0; i < 12; i++) K->w[W_MSR_CART_POS][i] = (float)T[i];
    for (int r = 0; r < 6; r++)
        for (int j = 0; j < N; j++) K->w[W_JACOBIAN][r * N + j] = (float)J[ROWS[r] * N + j];
    for (int i = 0; i < N * N; i++) K->w[W_MASS_MATRIX][i] = (float)M[i];
    Py_RETURN_NONE;
}

/* finite() -> bool: q and qd finite (the caller raises with diagnostics otherwise). */
static PyObject *Kernel_finite(Kernel *K, PyObject *unused) {
    (void)unused;
    const double *q = K->a[A_QPOS], *qd = K->a[A_QVEL];
    for (int j = 0; j < N; j++)
        if (!isfinite(q[j]) || !isfinite(qd[j])) Py_RETURN_FALSE;
    Py_RETURN_TRUE;
}

/* take_command(reals, fields) -> clamped: the KRC takes the fields flagged in ``fields`` (bit i:
 * field i of FIELD_START; cartPos, bit 1, is never taken here: it has its own check) from the
 * command's floats ``reals`` (float64[58]) into its setpoint block, each entry clamped to
 * [cmd_lo, cmd_hi]; a taken jntPos also sets last_delta = new - previous target. Returns the bits
 * of the fields where a clamp changed a value. */
static PyObject *Kernel_take_command(Kernel *K, PyObject *const *args, Py_ssize_t nargs) {
    if (nargs != 2) {
        PyErr_SetString(PyExc_TypeError, "take_command(reals, fields) takes 2 arguments");
        return NULL;
    }
    long fields = PyLong_AsLong(args[1]);
    if (fields == -1 && PyErr_Occurred()) return NULL;
    Py_buffer b;
    if (PyObject_GetBuffer(args[0], &b, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT) != 0) return NULL;
    if (b.itemsize != sizeof(double) || b.len != CMD_REALS * (Py_ssize_t)sizeof(double) || b.format == NULL || strcmp(b.format, "d") != 0) {
        PyBuffer_Release(&b);
        PyErr_SetString(PyExc_ValueError, "take_command: reals must be 58 contiguous float64");
        return NULL;
    }
    const double *x = (const double *)b.buf, *lo = K->a[A_CMD_LO], *hi = K->a[A_CMD_HI];
    double *blk = K->a[A_CMD_BLOCK], *dq = K->a[A_LAST_DELTA];
    long clamped = 0;
    fields &= ~2L;
    for (int f = 0; f < 8; f++) {
        if (!(fields & (1L << f))) continue;
        for (int i = FIELD_START[f]; i < FIELD_START[f + 1]; i++) {
            double v = x[i];
            if (v < lo[i]) { v = lo[i]; clamped |= 1L << f; }
            else if (v > hi[i]) { v = hi[i]; clamped |= 1L << f; }
            if (f == 0) dq[i] = v - blk[i];
            blk[i] = v;
        }
    }
    PyBuffer_Release(&b);
    return PyLong_FromLong(clamped);
}

static PyMethodDef Kernel_methods[] = {
    {"prepare", (PyCFunction)(void (*)(void))Kernel_prepare, METH_FASTCALL, "prepare(kinematics=True): mj_step1 once per state, M and g; J and T with kinematics"},
    {"invalidate", (PyCFunction)Kernel_invalidate, METH_NOARGS, "the state changed outside the kernel (reset): prepare again"},
    {"run", (PyCFunction)(void (*)(void))Kernel_run, METH_FASTCALL, "run(law, check_limits): one FRI cycle of substeps"},
    {"finite", (PyCFunction)Kernel_finite, METH_NOARGS, "q and qd are finite"},
    {"write_measurement", (PyCFunction)(void (*)(void))Kernel_write_measurement, METH_FASTCALL, "write_measurement(offset_source): prepare, then write the arm fields of the measurement (float32)"},
    {"take_command", (PyCFunction)(void (*)(void))Kernel_take_command, METH_FASTCALL, "take_command(reals, fields) -> clamped fields"},
    {NULL, NULL, 0, NULL},
};

static PyTypeObject KernelType = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "sim_server._cycle_kernel.CycleKernel",
    .tp_basicsize = sizeof(Kernel),
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "The emulator's physics cycle on MuJoCo (see sim_server/cycle_kernel.py).",
    .tp_new = Kernel_new,
    .tp_dealloc = (destructor)Kernel_dealloc,
    .tp_methods = Kernel_methods,
};

static struct PyModuleDef moduledef = {PyModuleDef_HEAD_INIT, "_cycle_kernel", "The emulator's physics cycle in C.", -1, NULL};

PyMODINIT_FUNC PyInit__cycle_kernel(void) {
    if (PyType_Ready(&KernelType) < 0) return NULL;
    PyObject *mod = PyModule_Create(&moduledef);
    if (mod == NULL) return NULL;
    Py_INCREF(&KernelType);
    if (PyModule_AddObject(mod, "CycleKernel", (PyObject *)&KernelType) < 0) {
        Py_DECREF(&KernelType);
        Py_DECREF(mod);
        return NULL;
    }
    PyModule_AddIntConstant(mod, "LAW_HOLD", LAW_HOLD);
    PyModule_AddIntConstant(mod, "LAW_JOINT_POSITION", LAW_JOINT_POSITION);
    PyModule_AddIntConstant(mod, "LAW_JOINT_IMPEDANCE", LAW_JOINT_IMPEDANCE);
    PyModule_AddIntConstant(mod, "LAW_CARTESIAN_IMPEDANCE", LAW_CARTESIAN_IMPEDANCE);
    PyModule_AddIntConstant(mod, "NJ", N);
    return mod;
}
