/* ChainKinematics.evaluate (chain_kinematics.py) in C: positions and position Jacobians of
 * frames on a revolute chain, for a batch of joint samples.
 *
 * Why C: the planner evaluates the chain at every time sample (101) at every solver iteration;
 * in numpy that is ~40 array calls per evaluation whose overhead (0.7 ms) was a fifth of
 * Alg. 1's time on the paper's T.1 for ~30 us of arithmetic. The numpy form in
 * chain_kinematics.py stays the definition; tests hold the two together (and both to the
 * ArmModel's Pinocchio kinematics).
 *
 * chain(T_world_base, origins, axes, q, frame_links, frame_X, out_pos, out_jac)
 *   T_world_base (16, row-major 4 x 4), origins (nq x 16: joint i's fixed transform from its
 *   parent link), axes (nq x 3, unit, in the joint frame), q (n x nq) [rad];
 *   frame_links (nf, float64 holding integers: -2 world, -1 base, i >= 0 the link after joint i),
 *   frame_X (nf x 16: the frame in its link); out_pos (nf x n x 3) [m],
 *   out_jac (nf x n x 3 x nq) [m/rad], the column of joint i: z_i x (p - o_i) for i <= link, else 0;
 *   or None: positions only.
 *
 * pullback(grad_a, grad_b, jac_a, jac_b, out)
 *   out[i] = grad_a[i] @ jac_a[i] + grad_b[i] @ jac_b[i]: grad_* (n x 3), jac_* (n x 3 x nq),
 *   out (n x nq) -- the joint gradient of a function of two points (ArmClearance's distances).
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <string.h>

#include "float64_buffer.h"

#define MAX_JOINTS 32
#define MAX_FRAMES 64

/* the skew matrix K of the unit axis and K K (Rodrigues: R = I + sin K + (1 - cos) K K) */
static void axis_matrices(const double *axis, double *K, double *KK) {
    const double k[9] = {0.0, -axis[2], axis[1], axis[2], 0.0, -axis[0], -axis[1], axis[0], 0.0};
    memcpy(K, k, sizeof k);
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) {
            double s = 0.0;
            for (int j = 0; j < 3; j++) s += k[3 * r + j] * k[3 * j + c];
            KK[3 * r + c] = s;
        }
}

static int get(PyObject *obj, Py_buffer *b, Py_ssize_t n, int writable, const char *name) {
    return get_float64(obj, b, n, writable, "chain", name);
}

/* Rigid transforms are kept as their top 3 rows (row-major, stride 4: the same layout as the
 * first 12 numbers of a row-major 4 x 4), so each joint costs two 3 x 3 products and a
 * translation instead of two 4 x 4 products (2.6x fewer operations than the 4 x 4 form). */
static void compute(const double *Twb, const double *origins, const double *axes, const double *q, Py_ssize_t n, int nq,
                    const double *links, const double *X, int nf, double *pos, double *jac) {
    double T[12], tmp[12];
    double link_T[MAX_JOINTS][12], z[MAX_JOINTS][3], o[MAX_JOINTS][3], K[MAX_JOINTS][9], KK[MAX_JOINTS][9];
    for (int i = 0; i < nq; i++) axis_matrices(axes + 3 * i, K[i], KK[i]);
    for (Py_ssize_t k = 0; k < n; k++) {
        memcpy(T, Twb, sizeof T);
        for (int i = 0; i < nq; i++) {
            const double *O = origins + 16 * i, *a = axes + 3 * i;
            for (int r = 0; r < 3; r++) { /* tmp = T @ O */
                const double *t = T + 4 * r;
                for (int c = 0; c < 3; c++) tmp[4 * r + c] = t[0] * O[c] + t[1] * O[4 + c] + t[2] * O[8 + c];
                tmp[4 * r + 3] = t[0] * O[3] + t[1] * O[7] + t[2] * O[11] + t[3];
                z[i][r] = tmp[4 * r] * a[0] + tmp[4 * r + 1] * a[1] + tmp[4 * r + 2] * a[2];
                o[i][r] = tmp[4 * r + 3];
            }
            double sn = sin(q[k * nq + i]), cm = 1.0 - cos(q[k * nq + i]), R[9];
            for (int j = 0; j < 9; j++) R[j] = ((j % 4) == 0 ? 1.0 : 0.0) + sn * K[i][j] + cm * KK[i][j];
            for (int r = 0; r < 3; r++) { /* T = tmp @ R (R has no translation) */
                const double *t = tmp + 4 * r;
                for (int c = 0; c < 3; c++) T[4 * r + c] = t[0] * R[c] + t[1] * R[3 + c] + t[2] * R[6 + c];
                T[4 * r + 3] = t[3];
            }
            memcpy(link_T[i], T, sizeof T);
        }
        for (int f = 0; f < nf; f++) {
            int link = (int)links[f];
            double *p = pos + ((Py_ssize_t)f * n + k) * 3;
            if (link == -2) {
                p[0] = p[1] = p[2] = 0.0;
                if (jac != NULL) memset(jac + ((Py_ssize_t)f * n + k) * 3 * nq, 0, 3 * (size_t)nq * sizeof(double));
                continue;
            }
            const double *B = link == -1 ? Twb : link_T[link];
            const double *x = X + 16 * f;
            for (int r = 0; r < 3; r++) p[r] = B[4 * r] * x[3] + B[4 * r + 1] * x[7] + B[4 * r + 2] * x[11] + B[4 * r + 3];
            if (jac == NULL) continue;
            double *J = jac + ((Py_ssize_t)f * n + k) * 3 * nq;
            memset(J, 0, 3 * (size_t)nq * sizeof(double));
            for (int i = 0; i <= link; i++) {
                double d0 = p[0] - o[i][0], d1 = p[1] - o[i][1], d2 = p[2] - o[i][2];
                J[0 * nq + i] = z[i][1] * d2 - z[i][2] * d1;
                J[1 * nq + i] = z[i][2] * d0 - z[i][0] * d2;
                J[2 * nq + i] = z[i][0] * d1 - z[i][1] * d0;
            }
        }
    }
}

static PyObject *chain(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    (void)self;
    if (nargs != 8) {
        PyErr_Format(PyExc_TypeError, "chain(T_world_base, origins, axes, q, frame_links, frame_X, out_pos, out_jac) takes 8 arguments, got %zd", nargs);
        return NULL;
    }
    Py_buffer bT, bO, bA, bq, bl, bX, bp, bj;
    PyObject *ret = NULL;
    if (get(args[0], &bT, 16, 0, "T_world_base") < 0) return NULL;
    if (get(args[2], &bA, -1, 0, "axes") < 0) goto e0;
    Py_ssize_t nq = bA.len / (Py_ssize_t)sizeof(double) / 3;
    if (nq < 1 || nq > MAX_JOINTS || bA.len != nq * 3 * (Py_ssize_t)sizeof(double)) {
        PyErr_Format(PyExc_ValueError, "chain: axes must hold 1 to %d joints x 3", MAX_JOINTS);
        goto e1;
    }
    if (get(args[1], &bO, 16 * nq, 0, "origins") < 0) goto e1;
    if (get(args[3], &bq, -1, 0, "q") < 0) goto e2;
    Py_ssize_t n = bq.len / (Py_ssize_t)sizeof(double) / nq;
    if (bq.len != n * nq * (Py_ssize_t)sizeof(double)) {
        PyErr_Format(PyExc_ValueError, "chain: q must be n x %zd float64", nq);
        goto e3;
    }
    if (get(args[4], &bl, -1, 0, "frame_links") < 0) goto e3;
    Py_ssize_t nf = bl.len / (Py_ssize_t)sizeof(double);
    if (nf < 1 || nf > MAX_FRAMES) {
        PyErr_Format(PyExc_ValueError, "chain: 1 to %d frames allowed, got %zd", MAX_FRAMES, nf);
        goto e4;
    }
    for (Py_ssize_t f = 0; f < nf; f++) {
        double v = ((const double *)bl.buf)[f];
        if (!(v == floor(v) && v >= -2.0 && v < (double)nq)) {
            PyErr_Format(PyExc_ValueError, "chain: frame_links[%zd] = %g not allowed; allowed: -2 (world), -1 (base), 0..%zd", f, v, nq - 1);
            goto e4;
        }
    }
    if (get(args[5], &bX, 16 * nf, 0, "frame_X") < 0) goto e4;
    if (get(args[6], &bp, nf * n * 3, 1, "out_pos") < 0) goto e5;
    int with_jac = args[7] != Py_None;
    if (with_jac && get(args[7], &bj, nf * n * 3 * nq, 1, "out_jac") < 0) goto e6;
    compute(bT.buf, bO.buf, bA.buf, bq.buf, n, (int)nq, bl.buf, bX.buf, (int)nf, bp.buf, with_jac ? bj.buf : NULL);
    Py_INCREF(Py_None);
    ret = Py_None;
    if (with_jac) PyBuffer_Release(&bj);
e6:
    PyBuffer_Release(&bp);
e5:
    PyBuffer_Release(&bX);
e4:
    PyBuffer_Release(&bl);
e3:
    PyBuffer_Release(&bq);
e2:
    PyBuffer_Release(&bO);
e1:
    PyBuffer_Release(&bA);
e0:
    PyBuffer_Release(&bT);
    return ret;
}

static PyObject *pullback(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    (void)self;
    if (nargs != 5) {
        PyErr_Format(PyExc_TypeError, "pullback(grad_a, grad_b, jac_a, jac_b, out) takes 5 arguments, got %zd", nargs);
        return NULL;
    }
    Py_buffer b[5];
    int held = 0;
    if (get_float64(args[0], &b[0], -1, 0, "pullback", "grad_a") < 0) return NULL;
    held = 1;
    Py_ssize_t n = b[0].len / (Py_ssize_t)sizeof(double) / 3;
    if (b[0].len != n * 3 * (Py_ssize_t)sizeof(double)) {
        PyErr_SetString(PyExc_ValueError, "pullback: grad_a must be n x 3 float64");
        goto fail;
    }
    if (get_float64(args[4], &b[1], -1, 1, "pullback", "out") < 0) goto fail;
    held = 2;
    Py_ssize_t nq = n ? b[1].len / (Py_ssize_t)sizeof(double) / n : 0;
    if (n && (nq < 1 || nq > MAX_JOINTS || b[1].len != n * nq * (Py_ssize_t)sizeof(double))) {
        PyErr_Format(PyExc_ValueError, "pullback: out must be n x nq float64 with n = %zd and 1 <= nq <= %d", n, MAX_JOINTS);
        goto fail;
    }
    const char *names[3] = {"grad_b", "jac_a", "jac_b"};
    const Py_ssize_t sizes[3] = {3 * n, 3 * n * nq, 3 * n * nq};
    for (int k = 0; k < 3; k++) {
        if (get_float64(args[k + 1], &b[held], sizes[k], 0, "pullback", names[k]) < 0) goto fail;
        held++;
    }
    {
        const double *ga = b[0].buf, *gb = b[2].buf, *ja = b[3].buf, *jb = b[4].buf;
        double *out = b[1].buf;
        for (Py_ssize_t i = 0; i < n; i++) {
            const double *A = ja + 3 * nq * i, *Bm = jb + 3 * nq * i, *u = ga + 3 * i, *v = gb + 3 * i;
            for (Py_ssize_t j = 0; j < nq; j++)
                out[nq * i + j] = u[0] * A[j] + u[1] * A[nq + j] + u[2] * A[2 * nq + j] + v[0] * Bm[j] + v[1] * Bm[nq + j] + v[2] * Bm[2 * nq + j];
        }
    }
    for (int k = held - 1; k >= 0; k--) PyBuffer_Release(&b[k]);
    Py_RETURN_NONE;
fail:
    for (int k = held - 1; k >= 0; k--) PyBuffer_Release(&b[k]);
    return NULL;
}

static PyMethodDef methods[] = {
    {"pullback", (PyCFunction)(void (*)(void))pullback, METH_FASTCALL, "d/dq of functions of segment ends: grad_a @ jac_a + grad_b @ jac_b per row (see the module source)."},
    {"chain", (PyCFunction)(void (*)(void))chain, METH_FASTCALL, "Frame positions and position Jacobians on a revolute chain over joint samples (see the module source)."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef moduledef = {PyModuleDef_HEAD_INIT, "_chain_kernel", "Batched chain kinematics in C.", -1, methods};

PyMODINIT_FUNC PyInit__chain_kernel(void) { return PyModule_Create(&moduledef); }
