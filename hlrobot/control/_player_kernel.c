/* ReferencePlayer.sample's arithmetic (reference_player.py) in C.
 *
 * Why C: a sample is ~40 flops, but in numpy it was a dozen calls (a multiply-add, six slice
 * copies, exp_so3, a 3 x 3 product): 23 us a cycle inside the loop (cold caches after the
 * blocking receive), a fifth of the loop's compute. The numpy form in reference_player.py stays
 * the definition; tests hold the two together.
 *
 * lerp(rows, steps, k, s, out_0, out_1, ...)
 *   rows (N x W), steps ((N-1) x W): row k of the trajectory's stacked quantities and its
 *   difference to row k+1; writes rows[k] + s steps[k] into the outputs in order (their lengths
 *   must add up to W).
 * geodesic(R, dlog, k, s, out_R)
 *   R (N x 3 x 3), dlog ((N-1) x 3): out_R = R[k] exp(s dlog[k]) (Rodrigues, as so3.exp_so3).
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <string.h>

#include "float64_buffer.h"

#define MAX_OUTS 8

/* k in [0, n_steps) and s finite, else a ValueError */
static int segment(PyObject *ko, PyObject *so, Py_ssize_t n_steps, Py_ssize_t *k, double *s, const char *fn) {
    *k = PyLong_AsSsize_t(ko);
    if (*k == -1 && PyErr_Occurred()) return -1;
    *s = PyFloat_AsDouble(so);
    if (*s == -1.0 && PyErr_Occurred()) return -1;
    if (*k < 0 || *k >= n_steps) {
        PyErr_Format(PyExc_ValueError, "%s: segment %zd not allowed; allowed: 0 to %zd", fn, *k, n_steps - 1);
        return -1;
    }
    if (!isfinite(*s)) {
        PyErr_Format(PyExc_ValueError, "%s: the fraction s must be finite", fn);
        return -1;
    }
    return 0;
}

static PyObject *lerp(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    (void)self;
    if (nargs < 5 || nargs > 4 + MAX_OUTS) {
        PyErr_Format(PyExc_TypeError, "lerp(rows, steps, k, s, out_0, ...) takes 5 to %d arguments, got %zd", 4 + MAX_OUTS, nargs);
        return NULL;
    }
    Py_buffer br, bs, bo[MAX_OUTS];
    int n_out = (int)nargs - 4, held = 0;
    PyObject *ret = NULL;
    if (get_float64(args[0], &br, -1, 0, "lerp", "rows") < 0) return NULL;
    if (get_float64(args[1], &bs, -1, 0, "lerp", "steps") < 0) goto e_rows;
    for (; held < n_out; held++)
        if (get_float64(args[4 + held], &bo[held], -1, 1, "lerp", "an output") < 0) goto e_outs;
    Py_ssize_t w = 0;
    for (int i = 0; i < n_out; i++) w += bo[i].len / (Py_ssize_t)sizeof(double);
    Py_ssize_t n_rows = w > 0 ? br.len / (Py_ssize_t)sizeof(double) / w : 0, n_steps = w > 0 ? bs.len / (Py_ssize_t)sizeof(double) / w : 0;
    if (w == 0 || n_rows * w * (Py_ssize_t)sizeof(double) != br.len || n_steps * w * (Py_ssize_t)sizeof(double) != bs.len || n_steps != n_rows - 1) {
        PyErr_Format(PyExc_ValueError, "lerp: rows (N x W) and steps ((N-1) x W) must match the outputs' total width %zd", w);
        goto e_outs;
    }
    Py_ssize_t k;
    double s;
    if (segment(args[2], args[3], n_steps, &k, &s, "lerp") < 0) goto e_outs;
    const double *a = (const double *)br.buf + k * w, *d = (const double *)bs.buf + k * w;
    Py_ssize_t j = 0;
    for (int i = 0; i < n_out; i++) {
        double *o = bo[i].buf;
        Py_ssize_t m = bo[i].len / (Py_ssize_t)sizeof(double);
        for (Py_ssize_t c = 0; c < m; c++, j++) o[c] = a[j] + s * d[j];
    }
    Py_INCREF(Py_None);
    ret = Py_None;
e_outs:
    while (held > 0) PyBuffer_Release(&bo[--held]);
    PyBuffer_Release(&bs);
e_rows:
    PyBuffer_Release(&br);
    return ret;
}

static PyObject *geodesic(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    (void)self;
    if (nargs != 5) {
        PyErr_Format(PyExc_TypeError, "geodesic(R, dlog, k, s, out_R) takes 5 arguments, got %zd", nargs);
        return NULL;
    }
    Py_buffer bR, bd, bo;
    PyObject *ret = NULL;
    if (get_float64(args[0], &bR, -1, 0, "geodesic", "R") < 0) return NULL;
    if (get_float64(args[1], &bd, -1, 0, "geodesic", "dlog") < 0) goto e0;
    if (get_float64(args[4], &bo, 9, 1, "geodesic", "out_R") < 0) goto e1;
    Py_ssize_t n = bR.len / (Py_ssize_t)sizeof(double) / 9, n_steps = bd.len / (Py_ssize_t)sizeof(double) / 3;
    if (n * 9 * (Py_ssize_t)sizeof(double) != bR.len || n_steps * 3 * (Py_ssize_t)sizeof(double) != bd.len || n_steps != n - 1) {
        PyErr_SetString(PyExc_ValueError, "geodesic: R must be N x 3 x 3 and dlog (N-1) x 3");
        goto e2;
    }
    Py_ssize_t k;
    double s;
    if (segment(args[2], args[3], n_steps, &k, &s, "geodesic") < 0) goto e2;
    const double *w = (const double *)bd.buf + 3 * k, *Rk = (const double *)bR.buf + 9 * k;
    double x = s * w[0], y = s * w[1], z = s * w[2];
    double t2 = x * x + y * y + z * z, theta = sqrt(t2), a, b;
    if (theta < 1e-8) {
        a = 1.0;
        b = 0.5;
    } else {
        a = sin(theta) / theta;
        b = (1.0 - cos(theta)) / t2;
    }
    double bxy = b * x * y, bxz = b * x * z, byz = b * y * z;
    double E[9] = {1.0 - b * (y * y + z * z), bxy - a * z, bxz + a * y,
                   bxy + a * z, 1.0 - b * (x * x + z * z), byz - a * x,
                   bxz - a * y, byz + a * x, 1.0 - b * (x * x + y * y)};
    double *o = bo.buf;
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) o[3 * r + c] = Rk[3 * r] * E[c] + Rk[3 * r + 1] * E[3 + c] + Rk[3 * r + 2] * E[6 + c];
    Py_INCREF(Py_None);
    ret = Py_None;
e2:
    PyBuffer_Release(&bo);
e1:
    PyBuffer_Release(&bd);
e0:
    PyBuffer_Release(&bR);
    return ret;
}

static PyMethodDef methods[] = {
    {"lerp", (PyCFunction)(void (*)(void))lerp, METH_FASTCALL, "rows[k] + s steps[k] into the outputs in order (see the module source)."},
    {"geodesic", (PyCFunction)(void (*)(void))geodesic, METH_FASTCALL, "R[k] exp(s dlog[k]) into out_R (see the module source)."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef moduledef = {PyModuleDef_HEAD_INIT, "_player_kernel", "The reference player's interpolation in C.", -1, methods};

PyMODINIT_FUNC PyInit__player_kernel(void) { return PyModule_Create(&moduledef); }
