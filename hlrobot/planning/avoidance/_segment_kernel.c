/* The golden-section search of Obstacle._segment_argmin (obstacles.py) for boxes and cylinders, in C.
 *
 * Why C: the search evaluates the obstacle's sdf 27 times along every link segment; in numpy
 * each evaluation is ~10 array calls, so the planner's cost function spent ~0.3 ms of call
 * overhead per obstacle on a few microseconds of arithmetic (67 % of Alg. 1's time in the
 * profile). The numpy form in obstacles.py stays the definition; tests hold the two to the
 * same u (the same steps in the same order: results agree to rounding).
 *
 * argmin(kind, size, center, rotation, a, b, out_u, iterations)
 *   kind 0 box (size = full edge lengths x y z), 1 cylinder (size = radius, height, unused);
 *   center (3), rotation (3 x 3, world from local, row-major), a, b (n x 3 world points),
 *   out_u (n): where on each segment a-b the sdf is smallest, in [0, 1].
 *
 * distance(kind, size, center, rotation, a, b, within, out_d, out_u, out_g, out_ga, out_gb, iterations)
 *   the whole of Obstacle.segment_distance for a box or cylinder (the same steps as the numpy
 *   form: the bounding-sphere test against ``within`` (< 0: search every segment), the sdf and
 *   its gradient at the closest point, the envelope-theorem end gradients and, for a far segment,
 *   the chain rule through the point nearest the centre); out_d, out_u (n), out_g, out_ga, out_gb (n x 3).
 *   After the search this replaced ~30 numpy calls per obstacle and evaluation (0.17-0.20 ms).
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <string.h>

#include "float64_buffer.h"

enum { KIND_BOX = 0, KIND_CYLINDER = 1 };

static double box_value(const double *p, const double *half) {
    double s = 0.0, m = -INFINITY;
    for (int i = 0; i < 3; i++) {
        double q = fabs(p[i]) - half[i];
        if (q > m) m = q;
        if (q > 0.0) s += q * q;
    }
    return sqrt(s) + (m < 0.0 ? m : 0.0);
}

static double cylinder_value(const double *p, const double *size) {
    double dr = sqrt(p[0] * p[0] + p[1] * p[1]) - size[0];
    double dz = fabs(p[2]) - 0.5 * size[1];
    double m = dr > dz ? dr : dz, ro = dr > 0.0 ? dr : 0.0, zo = dz > 0.0 ? dz : 0.0;
    return sqrt(ro * ro + zo * zo) + (m < 0.0 ? m : 0.0);
}

typedef double (*value_fn)(const double *, const double *);

static double along(value_fn f, const double *size, const double *a, const double *ab, double u) {
    double p[3] = {a[0] + u * ab[0], a[1] + u * ab[1], a[2] + u * ab[2]};
    return f(p, size);
}

static double search(value_fn f, const double *size, const double *a, const double *ab, int iterations) {
    const double r = (sqrt(5.0) - 1.0) / 2.0;
    double lo = 0.0, hi = 1.0;
    double x1 = hi - r * (hi - lo), x2 = lo + r * (hi - lo);
    double f1 = along(f, size, a, ab, x1), f2 = along(f, size, a, ab, x2);
    for (int k = 0; k < iterations; k++) {
        if (f1 <= f2) { /* the minimum lies in [lo, x2] */
            hi = x2;
            x2 = x1;
            x1 = hi - r * (hi - lo);
            f2 = f1;
            f1 = along(f, size, a, ab, x1);
        } else {
            lo = x1;
            x1 = x2;
            x2 = lo + r * (hi - lo);
            f1 = f2;
            f2 = along(f, size, a, ab, x2);
        }
    }
    /* the ends are candidates too; ties keep the first of 0, u, 1 (as numpy's argmin) */
    double u = 0.5 * (lo + hi), best = 0.0, fb = along(f, size, a, ab, 0.0);
    double fu = along(f, size, a, ab, u), f1e = along(f, size, a, ab, 1.0);
    if (fu < fb) { best = u; fb = fu; }
    if (f1e < fb) best = 1.0;
    return best;
}

#define TINY 1e-12

/* sdf and gradient in the local frame, as Box._local_sdf / Cylinder._local_sdf */
static double box_sdf(const double *p, const double *half, double *g) {
    double q[3], s[3], qo2 = 0.0, m = -INFINITY;
    int face = 0;
    for (int i = 0; i < 3; i++) {
        s[i] = p[i] >= 0.0 ? 1.0 : -1.0;
        q[i] = fabs(p[i]) - half[i];
        if (q[i] > m) { m = q[i]; face = i; }
        if (q[i] > 0.0) qo2 += q[i] * q[i];
    }
    double outside = sqrt(qo2), inside = m < 0.0 ? m : 0.0;
    if (outside > 0.0) {
        double den = outside > TINY ? outside : TINY;
        for (int i = 0; i < 3; i++) g[i] = s[i] * (q[i] > 0.0 ? q[i] : 0.0) / den;
    } else {
        for (int i = 0; i < 3; i++) g[i] = i == face ? s[i] : 0.0;
    }
    return outside + inside;
}

static double cylinder_sdf(const double *p, const double *size, double *g) {
    double rho = sqrt(p[0] * p[0] + p[1] * p[1]);
    double rx = 1.0, ry = 0.0;
    if (rho > TINY) { rx = p[0] / rho; ry = p[1] / rho; }
    double dr = rho - size[0], dz = fabs(p[2]) - 0.5 * size[1], sz = p[2] >= 0.0 ? 1.0 : -1.0;
    double out_r = dr > 0.0 ? dr : 0.0, out_z = dz > 0.0 ? dz : 0.0;
    double outside = hypot(out_r, out_z), m = dr > dz ? dr : dz;
    if (outside > 0.0) {
        double scale = 1.0 / (outside > TINY ? outside : TINY);
        g[0] = rx * out_r * scale; g[1] = ry * out_r * scale; g[2] = sz * out_z * scale;
    } else if (dr >= dz) { /* inside, nearer the mantle */
        g[0] = rx; g[1] = ry; g[2] = 0.0;
    } else { /* inside, nearer a cap */
        g[0] = 0.0; g[1] = 0.0; g[2] = sz;
    }
    return outside + (m < 0.0 ? m : 0.0);
}

static int get(PyObject *obj, Py_buffer *b, Py_ssize_t n, int writable, const char *name) {
    return get_float64(obj, b, n, writable, "argmin", name);
}

static PyObject *argmin(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    (void)self;
    if (nargs != 8) {
        PyErr_Format(PyExc_TypeError, "argmin(kind, size, center, rotation, a, b, out_u, iterations) takes 8 arguments, got %zd", nargs);
        return NULL;
    }
    long kind = PyLong_AsLong(args[0]);
    long iterations = PyLong_AsLong(args[7]);
    if (PyErr_Occurred()) return NULL;
    if (kind != KIND_BOX && kind != KIND_CYLINDER) {
        PyErr_Format(PyExc_ValueError, "argmin: unknown kind %ld (0 box, 1 cylinder)", kind);
        return NULL;
    }
    if (iterations < 0 || iterations > 200) {
        PyErr_Format(PyExc_ValueError, "argmin: iterations %ld not allowed; allowed: 0 to 200", iterations);
        return NULL;
    }
    Py_buffer bs, bc, bR, ba, bb, bu;
    if (get(args[1], &bs, 3, 0, "size") < 0) return NULL;
    if (get(args[2], &bc, 3, 0, "center") < 0) goto e1;
    if (get(args[3], &bR, 9, 0, "rotation") < 0) goto e2;
    if (get(args[6], &bu, -1, 1, "out_u") < 0) goto e3;
    Py_ssize_t n = bu.len / (Py_ssize_t)sizeof(double);
    if (get(args[4], &ba, 3 * n, 0, "a") < 0) goto e4;
    if (get(args[5], &bb, 3 * n, 0, "b") < 0) goto e5;
    const double *size = bs.buf, *c = bc.buf, *R = bR.buf, *A = ba.buf, *B = bb.buf;
    double *u = bu.buf;
    value_fn f = kind == KIND_BOX ? box_value : cylinder_value;
    double half[3] = {0.5 * size[0], 0.5 * size[1], 0.5 * size[2]};
    const double *sz = kind == KIND_BOX ? half : size;
    for (Py_ssize_t i = 0; i < n; i++) {
        /* local frame: p_local = (p - c) @ R, as obstacles.py */
        double a[3], b[3], ab[3];
        for (int j = 0; j < 3; j++) {
            a[j] = (A[3 * i] - c[0]) * R[j] + (A[3 * i + 1] - c[1]) * R[3 + j] + (A[3 * i + 2] - c[2]) * R[6 + j];
            b[j] = (B[3 * i] - c[0]) * R[j] + (B[3 * i + 1] - c[1]) * R[3 + j] + (B[3 * i + 2] - c[2]) * R[6 + j];
        }
        for (int j = 0; j < 3; j++) ab[j] = b[j] - a[j];
        u[i] = search(f, sz, a, ab, (int)iterations);
    }
    PyBuffer_Release(&bb);
    PyBuffer_Release(&ba);
    PyBuffer_Release(&bu);
    PyBuffer_Release(&bR);
    PyBuffer_Release(&bc);
    PyBuffer_Release(&bs);
    Py_RETURN_NONE;
e5:
    PyBuffer_Release(&ba);
e4:
    PyBuffer_Release(&bu);
e3:
    PyBuffer_Release(&bR);
e2:
    PyBuffer_Release(&bc);
e1:
    PyBuffer_Release(&bs);
    return NULL;
}

static int get_d(PyObject *obj, Py_buffer *b, Py_ssize_t n, int writable, const char *name) {
    return get_float64(obj, b, n, writable, "distance", name);
}

static PyObject *distance(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    (void)self;
    if (nargs != 13) {
        PyErr_Format(PyExc_TypeError, "distance(kind, size, center, rotation, a, b, within, out_d, out_u, out_g, out_ga, out_gb, iterations) takes 13 arguments, got %zd", nargs);
        return NULL;
    }
    long kind = PyLong_AsLong(args[0]);
    double within = PyFloat_AsDouble(args[6]);
    long iterations = PyLong_AsLong(args[12]);
    if (PyErr_Occurred()) return NULL;
    if (kind != KIND_BOX && kind != KIND_CYLINDER) {
        PyErr_Format(PyExc_ValueError, "distance: unknown kind %ld (0 box, 1 cylinder)", kind);
        return NULL;
    }
    if (iterations < 0 || iterations > 200) {
        PyErr_Format(PyExc_ValueError, "distance: iterations %ld not allowed; allowed: 0 to 200", iterations);
        return NULL;
    }
    Py_buffer buf[11];
    int held = 0;
    if (get_d(args[1], &buf[held], 3, 0, "size") < 0) goto fail;
    held++;
    if (get_d(args[2], &buf[held], 3, 0, "center") < 0) goto fail;
    held++;
    if (get_d(args[3], &buf[held], 9, 0, "rotation") < 0) goto fail;
    held++;
    if (get_d(args[8], &buf[held], -1, 1, "out_u") < 0) goto fail;
    held++;
    Py_ssize_t n = buf[3].len / (Py_ssize_t)sizeof(double);
    {
        PyObject *rest[7] = {args[4], args[5], args[7], args[9], args[10], args[11], NULL};
        const char *names[6] = {"a", "b", "out_d", "out_g", "out_ga", "out_gb"};
        const Py_ssize_t sizes[6] = {3 * n, 3 * n, n, 3 * n, 3 * n, 3 * n};
        for (int k = 0; k < 6; k++) {
            if (get_d(rest[k], &buf[held], sizes[k], k >= 2, names[k]) < 0) goto fail;
            held++;
        }
    }
    const double *size = buf[0].buf, *c = buf[1].buf, *R = buf[2].buf, *A = buf[4].buf, *B = buf[5].buf;
    double *U = buf[3].buf, *D = buf[6].buf, *G = buf[7].buf, *GA = buf[8].buf, *GB = buf[9].buf;
    double half[3] = {0.5 * size[0], 0.5 * size[1], 0.5 * size[2]};
    const double *sz = kind == KIND_BOX ? half : size;
    value_fn f = kind == KIND_BOX ? box_value : cylinder_value;
    double bounding = kind == KIND_BOX ? sqrt(half[0] * half[0] + half[1] * half[1] + half[2] * half[2]) : hypot(size[0], 0.5 * size[1]);
    for (Py_ssize_t i = 0; i < n; i++) {
        const double *a = A + 3 * i, *b = B + 3 * i;
        double ab[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
        double ca[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
        double den = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2];
        if (den < TINY) den = TINY;
        double u = 0.0;
        int far = 0;
        if (within >= 0.0) { /* bounding-sphere test at the point nearest the centre */
            u = (ca[0] * ab[0] + ca[1] * ab[1] + ca[2] * ab[2]) / den;
            u = u < 0.0 ? 0.0 : (u > 1.0 ? 1.0 : u);
            double e[3] = {a[0] + u * ab[0] - c[0], a[1] + u * ab[1] - c[1], a[2] + u * ab[2] - c[2]};
            far = sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]) - bounding >= within;
        }
        if (!far) {
            double al[3], abl[3];
            for (int j = 0; j < 3; j++) {
                al[j] = (a[0] - c[0]) * R[j] + (a[1] - c[1]) * R[3 + j] + (a[2] - c[2]) * R[6 + j];
                abl[j] = (b[0] - c[0]) * R[j] + (b[1] - c[1]) * R[3 + j] + (b[2] - c[2]) * R[6 + j] - al[j];
            }
            u = search(f, sz, al, abl, (int)iterations);
        }
        double pl[3], gl[3], g[3];
        for (int j = 0; j < 3; j++)
            pl[j] = (a[0] + u * ab[0] - c[0]) * R[j] + (a[1] + u * ab[1] - c[1]) * R[3 + j] + (a[2] + u * ab[2] - c[2]) * R[6 + j];
        D[i] = kind == KIND_BOX ? box_sdf(pl, half, gl) : cylinder_sdf(pl, size, gl);
        for (int j = 0; j < 3; j++) g[j] = gl[0] * R[3 * j] + gl[1] * R[3 * j + 1] + gl[2] * R[3 * j + 2];
        U[i] = u;
        for (int j = 0; j < 3; j++) {
            G[3 * i + j] = g[j];
            GA[3 * i + j] = (1.0 - u) * g[j];
            GB[3 * i + j] = u * g[j];
        }
        if (far && u > 0.0 && u < 1.0) { /* chain rule through u = ((c - a) . ab) / |ab|^2 */
            double gd = g[0] * ab[0] + g[1] * ab[1] + g[2] * ab[2];
            for (int j = 0; j < 3; j++) {
                double du_db = ca[j] / den - 2.0 * u * ab[j] / den;
                double du_da = -ca[j] / den - ab[j] / den + 2.0 * u * ab[j] / den;
                GA[3 * i + j] += gd * du_da;
                GB[3 * i + j] += gd * du_db;
            }
        }
    }
    for (int k = held - 1; k >= 0; k--) PyBuffer_Release(&buf[k]);
    Py_RETURN_NONE;
fail:
    for (int k = held - 1; k >= 0; k--) PyBuffer_Release(&buf[k]);
    return NULL;
}

static PyMethodDef methods[] = {
    {"distance", (PyCFunction)(void (*)(void))distance, METH_FASTCALL, "Obstacle.segment_distance of a box or cylinder (see the module source)."},
    {"argmin", (PyCFunction)(void (*)(void))argmin, METH_FASTCALL, "Golden-section argmin of a box's or cylinder's sdf along segments (see the module source)."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef moduledef = {PyModuleDef_HEAD_INIT, "_segment_kernel", "Obstacle-segment closest points in C.", -1, methods};

PyMODINIT_FUNC PyInit__segment_kernel(void) {
    PyObject *m = PyModule_Create(&moduledef);
    if (m == NULL) return NULL;
    PyModule_AddIntConstant(m, "BOX", KIND_BOX);
    PyModule_AddIntConstant(m, "CYLINDER", KIND_CYLINDER);
    return m;
}
