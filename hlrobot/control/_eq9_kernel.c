/* The algebra of the Eq. 9 controller (CartesianElbow) in C.
 *
 * Why C: after one Pinocchio pass (~6 us for every model term) the law is ~40 products and
 * sums of 6- and 7-vectors and 6 x 7 matrices; in numpy each costs ~1 us of call overhead, so
 * the law took ~50 us of a 1 ms cycle for ~2 us of arithmetic. The Python form in
 * cartesian_elbow.py stays the definition (``kernel: python``); tests hold both to it and to a
 * literal transcription of Eq. 7-9.
 *
 *   tau = J1^T F1 + x + (c - g)             x = J2^T (K2 e2 + D2 de2) - D_null qd + tau_jl
 *   F1  = K1 e1 + D1 de1 + Lambda1 (a_ref - dJ1 qd - (M^-1 J1^T)^T x)         (dynamic projector)
 *
 * which is the EE impedance and feed-forward (Eq. 7) plus N1 x with N1 = I - J1^T J1#^T,
 * J1# = M^-1 J1^T Lambda1 (Eq. 8-9), the projection folded into the one Lambda1 product. With
 * the static projector x is replaced by (I - J1^T (J1 J1^T + d^2 I)^-1 J1) x and does not enter
 * F1. Lambda1 = (J1 M^-1 J1^T)^-1 with eigenvalues floored at d^2, and with ``ratio`` damping
 * D1 = Lambda1^1/2 .* W from the same eigendecomposition (Jacobi rotations started from the
 * last cycle's eigenvectors: ~2 sweeps instead of ~6; M^-1 J1^T comes from a Cholesky of M
 * here, a Pinocchio call less than computeMinverse). ``tau_jl`` is the torque of
 * the joint-limit task (hlrobot/control/joint_limit_task.py), computed here from q and the limits.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <string.h>

#include "small_linalg.h"

#define N 7

enum { F_RATIO = 1, F_FEEDFORWARD = 2, F_ELBOW = 4, F_HAS_ELBOW_REF = 8, F_STATIC_PROJECTOR = 16 };

/* argument order of update(); each a float64 array of the given length */
enum {
    I_CMD, I_E1, I_E2, I_EIG,                          /* outputs (I_EIG: the warm start, in and out) */
    I_JW, I_DJW, I_M, I_NLE, I_G, I_Q, I_QD, I_P_EE, I_R_EE, I_P_EL, /* model terms at (q, qd) */
    I_P_REF, I_R_REF, I_V_REF, I_A_REF, I_P_EL_REF, I_V_EL_REF,
    I_GAINS,
    I_COUNT
};
/* the command block's layout (hlrobot/driver/command.py, COMMAND_ARRAYS; checked in cartesian_elbow.py) */
enum { CMD_Q = 0, CMD_TAU = N, CMD_STIFFNESS = 2 * N, CMD_DAMPING = 3 * N, CMD_LEN = 4 * N + 34, CMD_FT = CMD_LEN - 6 };
/* the gains block: K1, D1 (fixed damping), W (ratio damping weights), K2, D2, q_min, q_max */
enum { G_K1 = 0, G_D1 = 6, G_W = 12, G_K2 = 48, G_D2 = 51, G_Q_MIN = 54, G_Q_MAX = 54 + N, G_LEN = 54 + 2 * N };
/* the warm start: the eigenvectors of the last J1 M^-1 J1^T and how many cycles they were carried */
enum { EIG_V = 0, EIG_AGE = 36, EIG_LEN = 37 };
#define EIG_MAX_AGE 1000.0 /* a cold decomposition this often: rounding in V cannot accumulate */
static const Py_ssize_t LEN[I_COUNT] = {
    CMD_LEN, 6, 3, EIG_LEN,
    6 * N, 6 * N, N * N, N, N, N, N, 3, 9, 3,
    3, 9, 6, 6, 3, 3,
    G_LEN,
};
static const char *NAME[I_COUNT] = {
    "command block", "e1", "e2", "eig", "JwT", "dJwT", "MT", "nle", "g", "q", "qd", "p_ee", "R_ee_T", "p_elbow",
    "p_ref", "R_ref", "v_ref", "a_ref", "p_elbow_ref", "v_elbow_ref", "gains",
};

/* the joint-limit task's gains (hlrobot/control/joint_limit_task.py); zone 0: off */
typedef struct { double zone, k, d; } JointLimitGains;

/* the command when the law cannot be computed (M not positive definite: a non-finite state):
 * non-finite, so that the safety filter replaces it by a hold */
static void no_law(double *cmd, const double *q) {
    for (int k = 0; k < N; k++) cmd[CMD_Q + k] = q[k], cmd[CMD_TAU + k] = NAN;
}

/* eigendecomposition of the symmetric A (destroyed): warm from the last cycle's eigenvectors */
static void eigen(double *A, double *w, double *V, double *eig) {
    double age = eig[EIG_AGE];
    if (age >= 1.0 && age < EIG_MAX_AGE) {
        const double *V0 = eig + EIG_V;
        double AV[36];
        for (int i = 0; i < 6; i++)
            for (int j = 0; j < 6; j++) {
                double s = 0.0;
                for (int k = 0; k < 6; k++) s += A[i * 6 + k] * V0[k * 6 + j];
                AV[i * 6 + j] = s;
            }
        for (int i = 0; i < 6; i++)
            for (int j = 0; j < 6; j++) {
                double s = 0.0;
                for (int k = 0; k < 6; k++) s += V0[k * 6 + i] * AV[k * 6 + j];
                A[i * 6 + j] = s;
            }
        for (int i = 0; i < 6; i++)
            for (int j = i + 1; j < 6; j++) A[i * 6 + j] = A[j * 6 + i] = 0.5 * (A[i * 6 + j] + A[j * 6 + i]);
        memcpy(V, V0, sizeof(double) * 36);
        jacobi6_rotate(A, w, V);
        eig[EIG_AGE] = age + 1.0;
    } else {
        jacobi6(A, w, V);
        eig[EIG_AGE] = 1.0;
    }
    memcpy(eig + EIG_V, V, sizeof(double) * 36);
}

/* A frame's world-aligned Jacobian [v; w] (6 x N, row-major) at its origin p from Pinocchio's
 * world-frame joint Jacobians (JwT: N x 6, row k = joint k's column [v_o; w], v_o the velocity of
 * the point at the world origin): v_p = v_o + w x p on the frame's first ncol joints, 0 after.
 * With dJwT and pd (the origin's velocity) the same for the time derivative:
 * d/dt (v_o + w x p) = dv_o + dw x p + w x pd. Pinocchio's getFrameJacobian(TimeVariation) with
 * LOCAL_WORLD_ALIGNED are these (tests hold them together). */
static void frame_jacobian(const double *JwT, const double *p, int ncol, double *J) {
    for (int k = 0; k < N; k++) {
        const double *c = JwT + 6 * k;
        int on = k < ncol;
        double w0 = on ? c[3] : 0.0, w1 = on ? c[4] : 0.0, w2 = on ? c[5] : 0.0;
        J[0 * N + k] = on ? c[0] + w1 * p[2] - w2 * p[1] : 0.0;
        J[1 * N + k] = on ? c[1] + w2 * p[0] - w0 * p[2] : 0.0;
        J[2 * N + k] = on ? c[2] + w0 * p[1] - w1 * p[0] : 0.0;
        J[3 * N + k] = w0, J[4 * N + k] = w1, J[5 * N + k] = w2;
    }
}

static void frame_jacobian_dot(const double *JwT, const double *dJwT, const double *p, const double *pd, int ncol, double *dJ) {
    frame_jacobian(dJwT, p, ncol, dJ);
    for (int k = 0; k < ncol; k++) { /* + w x pd */
        const double *c = JwT + 6 * k;
        dJ[0 * N + k] += c[4] * pd[2] - c[5] * pd[1];
        dJ[1 * N + k] += c[5] * pd[0] - c[3] * pd[2];
        dJ[2 * N + k] += c[3] * pd[1] - c[4] * pd[0];
    }
}

static void law(double **a, double d_null, double damping, long flags, JointLimitGains jl, int ncol_ee, int ncol_el) {
    const double *M = a[I_M], *qd = a[I_QD], *gains = a[I_GAINS], *p_ee = a[I_P_EE], *RT = a[I_R_EE];
    double *cmd = a[I_CMD], *tau = cmd + CMD_TAU, *e1 = a[I_E1], *e2 = a[I_E2];
    double J1[6 * N], dJ1[6 * N], J2[6 * N], T[16], pd[3];
    double L[N * N], MinvJ1T[N * 6], A[36], w[6], V[36], Vs[36], Lam[36], D1[36];
    frame_jacobian(a[I_JW], p_ee, ncol_ee, J1);
    for (int i = 0; i < 3; i++) {
        double s = 0.0;
        for (int k = 0; k < N; k++) s += J1[i * N + k] * qd[k];
        pd[i] = s;
    }
    if (flags & F_FEEDFORWARD) frame_jacobian_dot(a[I_JW], a[I_DJW], p_ee, pd, ncol_ee, dJ1);
    if (flags & F_HAS_ELBOW_REF) frame_jacobian(a[I_JW], a[I_P_EL], ncol_el, J2);
    for (int i = 0; i < 3; i++) { /* T_world_ee, row-major, from R^T's memory (Pinocchio's column-major R) */
        for (int j = 0; j < 3; j++) T[i * 4 + j] = RT[j * 3 + i];
        T[i * 4 + 3] = p_ee[i];
    }
    /* M^-1 J1^T by Cholesky; M given as M^T (DataViews.MT): its lower triangle is
     * M's upper one, which Pinocchio always fills */
    for (int i = 0; i < N; i++)
        for (int j = 0; j <= i; j++) L[i * N + j] = M[i * N + j];
    if (cholesky(L, N) != 0) {
        no_law(cmd, a[I_Q]);
        return;
    }
    for (int r = 0; r < 6; r++) {
        double col[N];
        for (int k = 0; k < N; k++) col[k] = J1[r * N + k];
        chol_solve(L, N, col);
        for (int k = 0; k < N; k++) MinvJ1T[k * 6 + r] = col[k];
    }
    for (int i = 0; i < 6; i++)
        for (int j = 0; j < 6; j++) {
            double s = 0.0;
            for (int k = 0; k < N; k++) s += J1[i * N + k] * MinvJ1T[k * 6 + j];
            A[i * 6 + j] = s;
        }
    for (int i = 0; i < 6; i++)
        for (int j = i + 1; j < 6; j++) A[i * 6 + j] = A[j * 6 + i] = 0.5 * (A[i * 6 + j] + A[j * 6 + i]);
    eigen(A, w, V, a[I_EIG]);
    double floor = damping * damping;
    for (int k = 0; k < 6; k++) {
        double s = 1.0 / sqrt(w[k] > floor ? w[k] : floor);
        for (int i = 0; i < 6; i++) Vs[i * 6 + k] = V[i * 6 + k] * s;
    }
    for (int i = 0; i < 6; i++)
        for (int j = 0; j < 6; j++) {
            double s = 0.0, r = 0.0;
            for (int k = 0; k < 6; k++) {
                s += Vs[i * 6 + k] * Vs[j * 6 + k];
                r += Vs[i * 6 + k] * V[j * 6 + k];
            }
            Lam[i * 6 + j] = s;
            D1[i * 6 + j] = (flags & F_RATIO) ? r * gains[G_W + i * 6 + j] : (i == j ? gains[G_D1 + i] : 0.0);
        }
    /* EE pose error and its rate */
    const double *pr = a[I_P_REF], *Rr = a[I_R_REF], *vr = a[I_V_REF];
    double Rerr[9], de1[6], F1[6], u[6] = {0}, x[N] = {0};
    for (int i = 0; i < 3; i++) e1[i] = pr[i] - T[i * 4 + 3];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) Rerr[i * 3 + j] = Rr[i * 3] * T[j * 4] + Rr[i * 3 + 1] * T[j * 4 + 1] + Rr[i * 3 + 2] * T[j * 4 + 2];
    log_so3(Rerr, e1 + 3);
    for (int i = 0; i < 6; i++) {
        double s = 0.0;
        for (int k = 0; k < N; k++) s += J1[i * N + k] * qd[k];
        de1[i] = vr[i] - s;
    }
    /* the elbow task's torque x, and how it enters (projection) */
    int use_u = 0;
    if (flags & F_ELBOW) {
        if (flags & F_HAS_ELBOW_REF) {
            const double *pe = a[I_P_EL], *per = a[I_P_EL_REF], *ver = a[I_V_EL_REF], *K2 = gains + G_K2, *D2 = gains + G_D2;
            double f2[3];
            for (int i = 0; i < 3; i++) {
                double s = 0.0;
                for (int k = 0; k < N; k++) s += J2[i * N + k] * qd[k];
                e2[i] = per[i] - pe[i];
                f2[i] = K2[i] * e2[i] + D2[i] * (ver[i] - s);
            }
            for (int k = 0; k < N; k++) x[k] = J2[k] * f2[0] + J2[N + k] * f2[1] + J2[2 * N + k] * f2[2];
        } else {
            e2[0] = e2[1] = e2[2] = 0.0;
        }
        for (int k = 0; k < N; k++) x[k] -= d_null * qd[k];
        if (jl.zone > 0.0) { /* joint-limit task: spring and one-sided damper inside the zone */
            const double *q = a[I_Q], *qmin = gains + G_Q_MIN, *qmax = gains + G_Q_MAX;
            for (int k = 0; k < N; k++) {
                double lo = jl.zone - (q[k] - qmin[k]), hi = jl.zone - (qmax[k] - q[k]);
                lo = lo > 0.0 ? lo : 0.0;
                hi = hi > 0.0 ? hi : 0.0;
                double t = jl.k * (lo - hi);
                if (qd[k] < 0.0) t -= jl.d / jl.zone * qd[k] * lo;
                if (qd[k] > 0.0) t -= jl.d / jl.zone * qd[k] * hi;
                x[k] += t;
            }
        }
        if (flags & F_STATIC_PROJECTOR) {
            /* x <- x - J1^T (J1 J1^T + d^2 I)^-1 J1 x */
            double G[36], y[6];
            for (int i = 0; i < 6; i++) {
                for (int j = 0; j < 6; j++) {
                    double s = 0.0;
                    for (int k = 0; k < N; k++) s += J1[i * N + k] * J1[j * N + k];
                    G[i * 6 + j] = s + (i == j ? floor : 0.0);
                }
                double s = 0.0;
                for (int k = 0; k < N; k++) s += J1[i * N + k] * x[k];
                y[i] = s;
            }
            if (cholesky(G, 6) == 0) {
                chol_solve(G, 6, y);
                for (int k = 0; k < N; k++) {
                    double s = 0.0;
                    for (int i = 0; i < 6; i++) s += J1[i * N + k] * y[i];
                    x[k] -= s;
                }
            }
        } else {
            for (int r = 0; r < 6; r++) {
                double s = 0.0;
                for (int k = 0; k < N; k++) s += MinvJ1T[k * 6 + r] * x[k];
                u[r] = -s;
            }
            use_u = 1;
        }
    }
    if (flags & F_FEEDFORWARD) {
        const double *ar = a[I_A_REF];
        for (int i = 0; i < 6; i++) {
            double s = 0.0;
            for (int k = 0; k < N; k++) s += dJ1[i * N + k] * qd[k];
            u[i] += ar[i] - s;
        }
        use_u = 1;
    }
    const double *K1 = gains + G_K1;
    for (int i = 0; i < 6; i++) {
        double s = K1[i] * e1[i];
        for (int j = 0; j < 6; j++) s += D1[i * 6 + j] * de1[j];
        if (use_u)
            for (int j = 0; j < 6; j++) s += Lam[i * 6 + j] * u[j];
        F1[i] = s;
    }
    for (int k = 0; k < N; k++) {
        double s = 0.0;
        for (int i = 0; i < 6; i++) s += J1[i * N + k] * F1[i];
        if (flags & F_ELBOW) s += x[k];
        if (flags & F_FEEDFORWARD) s += a[I_NLE][k] - a[I_G][k];
        tau[k] = s;
    }
    /* the rest of the torque command (TorqueController._emit): the setpoint mirrors q, no KRC spring */
    for (int k = 0; k < N; k++) cmd[CMD_Q + k] = a[I_Q][k], cmd[CMD_STIFFNESS + k] = 0.0, cmd[CMD_DAMPING + k] = 0.0;
    for (int k = 0; k < 6; k++) cmd[CMD_FT + k] = 0.0;
}

/* update(command_block, e1, e2, eig, JwT, dJwT, MT, nle, g, q, qd, p_ee, R_ee_T, p_elbow, p_ref,
 *        R_ref, v_ref, a_ref, p_elbow_ref, v_elbow_ref, gains, d_null, damping, flags,
 *        jl_zone, jl_stiffness, jl_damping, ncol_ee, ncol_elbow)
 * All arrays contiguous float64, Pinocchio's data as its column-major memory (hlrobot/model/
 * data_views.py): JwT, dJwT = data.J^T, data.dJ^T (N x 6); MT = M^T (only its lower triangle is
 * read); p_ee, R_ee_T, p_elbow: the frames' placements (R^T); ncol_*: how many leading joints
 * move the frame. Writes the torque command into the
 * Command's block (q_rad = q, tau_nm [Nm], no stiffness, damping or wrench), e1 [m; rad], e2 [m]
 * and the eigen warm start (eig: zeros = start cold). */
static PyObject *update(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    (void)self;
    if (nargs != I_COUNT + 8) {
        PyErr_Format(PyExc_TypeError, "update takes %d arguments, got %zd", I_COUNT + 8, nargs);
        return NULL;
    }
    double d_null = PyFloat_AsDouble(args[I_COUNT]);
    double damping = PyFloat_AsDouble(args[I_COUNT + 1]);
    long flags = PyLong_AsLong(args[I_COUNT + 2]);
    JointLimitGains jl = {PyFloat_AsDouble(args[I_COUNT + 3]), PyFloat_AsDouble(args[I_COUNT + 4]), PyFloat_AsDouble(args[I_COUNT + 5])};
    long ncol_ee = PyLong_AsLong(args[I_COUNT + 6]), ncol_el = PyLong_AsLong(args[I_COUNT + 7]);
    if (PyErr_Occurred()) return NULL;
    if (ncol_ee < 1 || ncol_ee > N || ncol_el < 1 || ncol_el > N) {
        PyErr_Format(PyExc_ValueError, "update: ncol_ee = %ld, ncol_elbow = %ld not allowed; allowed: 1 to %d", ncol_ee, ncol_el, N);
        return NULL;
    }
    Py_buffer b[I_COUNT];
    double *a[I_COUNT];
    int got = 0;
    PyObject *ret = NULL;
    for (; got < I_COUNT; got++) {
        int writable = got <= I_EIG;
        if (PyObject_GetBuffer(args[got], &b[got], PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0)) != 0) goto done;
        if (b[got].itemsize != sizeof(double) || b[got].format == NULL || strcmp(b[got].format, "d") != 0 || b[got].len != LEN[got] * (Py_ssize_t)sizeof(double)) {
            PyErr_Format(PyExc_ValueError, "update: %s must be %zd contiguous float64, got %zd bytes", NAME[got], LEN[got], b[got].len);
            got++;
            goto done;
        }
        a[got] = (double *)b[got].buf;
    }
    law(a, d_null, damping, flags, jl, (int)ncol_ee, (int)ncol_el);
    ret = Py_None;
    Py_INCREF(ret);
done:
    for (int i = 0; i < got; i++) PyBuffer_Release(&b[i]);
    return ret;
}

static PyMethodDef methods[] = {
    {"update", (PyCFunction)(void (*)(void))update, METH_FASTCALL, "The Eq. 9 law from the model terms (see the module source)."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef moduledef = {PyModuleDef_HEAD_INIT, "_eq9_kernel", "The Eq. 9 controller's algebra in C.", -1, methods};

PyMODINIT_FUNC PyInit__eq9_kernel(void) {
    PyObject *m = PyModule_Create(&moduledef);
    if (m == NULL) return NULL;
    PyModule_AddIntConstant(m, "RATIO", F_RATIO);
    PyModule_AddIntConstant(m, "FEEDFORWARD", F_FEEDFORWARD);
    PyModule_AddIntConstant(m, "ELBOW", F_ELBOW);
    PyModule_AddIntConstant(m, "HAS_ELBOW_REF", F_HAS_ELBOW_REF);
    PyModule_AddIntConstant(m, "STATIC_PROJECTOR", F_STATIC_PROJECTOR);
    return m;
}
