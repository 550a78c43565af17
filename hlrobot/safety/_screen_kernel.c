/* The safety filter's screen for torque commands (hlrobot/safety/screen.py) in C.
 *
 * Why C: on a torque command every check of the filter passes in nearly every cycle, and the
 * eight Python checks cost ~16 us of a 1 ms cycle to find that out (~30 us inside the loop,
 * with cold caches after the blocking receive). The screen answers one question in one call:
 * is every value clear of every limit by a margin? Only then does the filter skip the checks
 * (nothing would fire, nothing would change); anything else -- a value near or past a limit, a
 * non-finite number anywhere -- goes through the Python checks, which stay the definition of
 * what the filter does. The thresholds come already tightened by that margin (screen.py).
 *
 * clean(thresholds, block, q, qd, JwT, p, ncol, prev, dt) -> bool
 *   thresholds: 6n + 9 float64 (layout in screen.py); block: the Command's block (4n + 34);
 *   q, qd: the measured state (n); JwT, p, ncol: the checked frame's kinematics at q
 *   (hlrobot/safety/kinematics.py: the world-frame joint Jacobians, one joint per row [v_o; w],
 *   n x 6; the frame's origin [m]; the joints that move it), or None, None, 0 (no arm model: the
 *   Cartesian checks do not apply); the frame's velocity is v = sum_k<ncol (v_o,k + w_k x p) qd_k;
 *   prev: the previous command's
 *   q_rad and tau_nm (2n), overwritten with this command's when the answer is True.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <string.h>

#include "float64_buffer.h"

#define FINITE_BOUND 1e300 /* the filter's finite check is a sum: keep far from its overflow */

static int clear(const double *th, const double *blk, Py_ssize_t n, const double *q, const double *qd,
                 const double *JwT, const double *p, int ncol) {
    const double *q_hi = th, *q_lo = th + n, *half_inv_a = th + 2 * n, *qd_max = th + 3 * n;
    const double *tau_max = th + 4 * n, *ws_hi = th + 6 * n, *ws_lo = th + 6 * n + 3;
    const double rest_v = th[6 * n + 6], rest_s = th[6 * n + 7], ee_vmax = th[6 * n + 8];
    const double *q_cmd = blk, *tau = blk + n, *stiffness = blk + 2 * n;
    for (Py_ssize_t i = 0, len = 4 * n + 34; i < len; i++)
        if (!(fabs(blk[i]) <= FINITE_BOUND)) return 0;
    for (Py_ssize_t j = 0; j < n; j++) {
        double qj = q[j], vj = qd[j];
        if (!isfinite(qj) || !isfinite(vj)) return 0;
        double stop = qj + vj * fabs(vj) * half_inv_a[j];
        if ((vj > rest_v && stop > q_hi[j]) || (vj < -rest_v && stop < q_lo[j])) return 0;
        if (stiffness[j] > 0.0 && !(q_lo[j] < q_cmd[j] && q_cmd[j] < q_hi[j])) return 0;
        if (fabs(vj) > qd_max[j]) return 0;
        if (fabs(tau[j]) > tau_max[j]) return 0;
    }
    if (JwT != NULL) {
        double v[3] = {0.0, 0.0, 0.0};
        for (int k = 0; k < ncol; k++) {
            const double *c = JwT + 6 * k;
            v[0] += (c[0] + (c[4] * p[2] - c[5] * p[1])) * qd[k];
            v[1] += (c[1] + (c[5] * p[0] - c[3] * p[2])) * qd[k];
            v[2] += (c[2] + (c[3] * p[1] - c[4] * p[0])) * qd[k];
        }
        for (int i = 0; i < 3; i++) {
            if (!isfinite(p[i]) || !isfinite(v[i])) return 0;
            if ((p[i] > ws_hi[i] && v[i] > rest_s) || (p[i] < ws_lo[i] && v[i] < -rest_s)) return 0;
        }
        if (sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) > ee_vmax) return 0;
    }
    return 1;
}

static int rate_clear(const double *th, const double *tau, const double *prev_tau, Py_ssize_t n, double dt) {
    const double *rate_max = th + 5 * n;
    for (Py_ssize_t j = 0; j < n; j++)
        if (fabs((tau[j] - prev_tau[j]) / dt) > rate_max[j]) return 0;
    return 1;
}

static PyObject *clean(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    (void)self;
    if (nargs != 9) {
        PyErr_Format(PyExc_TypeError, "clean(thresholds, block, q, qd, JwT, p, ncol, prev, dt) takes 9 arguments, got %zd", nargs);
        return NULL;
    }
    double dt = PyFloat_AsDouble(args[8]);
    long ncol = PyLong_AsLong(args[6]);
    if (dt == -1.0 && PyErr_Occurred()) return NULL;
    if (!(dt > 0.0 && isfinite(dt))) {
        PyErr_SetString(PyExc_ValueError, "clean: dt must be a finite number > 0 [s]");
        return NULL;
    }
    if (ncol == -1 && PyErr_Occurred()) return NULL;
    int cartesian = args[4] != Py_None;
    if (cartesian != (args[5] != Py_None)) {
        PyErr_SetString(PyExc_ValueError, "clean: JwT and p must both be float64 arrays (n x 6 and 3) or both None");
        return NULL;
    }
    Py_buffer bt, bb, bq, bqd, bp, bv, bprev;
    PyObject *ret = NULL;
    if (get_float64(args[0], &bt, -1, 0, "clean", "thresholds") < 0) return NULL;
    Py_ssize_t n = (bt.len / (Py_ssize_t)sizeof(double) - 9) / 6;
    if (n < 1 || (6 * n + 9) * (Py_ssize_t)sizeof(double) != bt.len) {
        PyErr_Format(PyExc_ValueError, "clean: thresholds must be 6 n + 9 float64 for n joints, got %zd bytes", bt.len);
        goto e_t;
    }
    if (get_float64(args[1], &bb, 4 * n + 34, 0, "clean", "block") < 0) goto e_t;
    if (get_float64(args[2], &bq, n, 0, "clean", "q") < 0) goto e_b;
    if (get_float64(args[3], &bqd, n, 0, "clean", "qd") < 0) goto e_q;
    if (cartesian && (ncol < 1 || ncol > n)) {
        PyErr_Format(PyExc_ValueError, "clean: ncol = %ld not allowed; allowed: 1 to %zd", ncol, n);
        goto e_qd;
    }
    if (cartesian && get_float64(args[4], &bp, 6 * n, 0, "clean", "JwT") < 0) goto e_qd;
    if (cartesian && get_float64(args[5], &bv, 3, 0, "clean", "p") < 0) goto e_p;
    if (get_float64(args[7], &bprev, 2 * n, 1, "clean", "prev") < 0) goto e_v;
    const double *th = bt.buf, *blk = bb.buf;
    double *prev = bprev.buf;
    int ok = clear(th, blk, n, bq.buf, bqd.buf, cartesian ? bp.buf : NULL, cartesian ? bv.buf : NULL, (int)ncol)
             && rate_clear(th, blk + n, prev + n, n, dt);
    if (ok) memcpy(prev, blk, 2 * n * sizeof(double)); /* q_rad and tau_nm lead the block */
    ret = PyBool_FromLong(ok);
    PyBuffer_Release(&bprev);
e_v:
    if (cartesian) PyBuffer_Release(&bv);
e_p:
    if (cartesian) PyBuffer_Release(&bp);
e_qd:
    PyBuffer_Release(&bqd);
e_q:
    PyBuffer_Release(&bq);
e_b:
    PyBuffer_Release(&bb);
e_t:
    PyBuffer_Release(&bt);
    return ret;
}

static PyMethodDef methods[] = {
    {"clean", (PyCFunction)(void (*)(void))clean, METH_FASTCALL, "Every value of a torque command and its state clear of every limit (see the module source)."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef moduledef = {PyModuleDef_HEAD_INIT, "_screen_kernel", "The safety filter's screen for torque commands in C.", -1, methods};

PyMODINIT_FUNC PyInit__screen_kernel(void) { return PyModule_Create(&moduledef); }
