/* Borrowing a contiguous float64 buffer from a Python object, with a named error.
 *
 * Header-only (a static function): included by the kernels that take numpy arrays and write
 * their results in place (_segment_kernel.c, _chain_kernel.c, _player_kernel.c). Include
 * <Python.h> first.
 */
#ifndef HLROBOT_FLOAT64_BUFFER_H
#define HLROBOT_FLOAT64_BUFFER_H

#include <string.h>

/* Fill b from obj: C-contiguous float64 of n elements (n < 0: any length), writable if asked.
 * Returns 0, or -1 with a ValueError "<fn>: <name> must be ..." set and nothing held. */
static int get_float64(PyObject *obj, Py_buffer *b, Py_ssize_t n, int writable, const char *fn, const char *name) {
    if (PyObject_GetBuffer(obj, b, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0)) != 0) return -1;
    if (b->itemsize != sizeof(double) || b->format == NULL || strcmp(b->format, "d") != 0 || (n >= 0 && b->len != n * (Py_ssize_t)sizeof(double))) {
        PyErr_Format(PyExc_ValueError, "%s: %s must be %zd contiguous float64, got %zd bytes", fn, name, n, b->len);
        PyBuffer_Release(b);
        return -1;
    }
    return 0;
}

#endif
