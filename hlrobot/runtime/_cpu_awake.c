/* Keep one CPU out of its idle state: a PAUSE loop at the lowest scheduling class.
 *
 * hold(cpu) pins the calling thread to ``cpu``, switches it to SCHED_IDLE and spins on the
 * PAUSE instruction (YIELD on arm64) without the GIL, forever: it is meant to be the only thing
 * a helper process does (hlrobot.runtime.cpu_awake). Under SCHED_IDLE it runs only while no
 * other task wants that CPU, and any task that becomes runnable preempts it at once, so it takes
 * no time from anyone; it only keeps the CPU (a virtual CPU: its hypervisor thread) from halting
 * between two cycles of the control loop, after which caches and branch predictors start cold.
 */
#define _GNU_SOURCE
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <errno.h>
#include <sched.h>
#include <string.h>

static inline void relax(void) {
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#elif defined(__aarch64__)
    __asm__ volatile("yield");
#endif
}

static PyObject *hold(PyObject *self, PyObject *args) {
    (void)self;
    int cpu;
    if (!PyArg_ParseTuple(args, "i", &cpu)) return NULL;
#ifdef __linux__
    cpu_set_t set;
    CPU_ZERO(&set);
    if (cpu < 0 || cpu >= CPU_SETSIZE) {
        PyErr_Format(PyExc_ValueError, "hold: CPU %d out of range 0..%d", cpu, CPU_SETSIZE - 1);
        return NULL;
    }
    CPU_SET(cpu, &set);
    if (sched_setaffinity(0, sizeof set, &set) != 0) return PyErr_SetFromErrno(PyExc_OSError);
    struct sched_param p = {0};
    if (sched_setscheduler(0, SCHED_IDLE, &p) != 0) return PyErr_SetFromErrno(PyExc_OSError);
#else
    PyErr_SetString(PyExc_OSError, "hold: Linux only (SCHED_IDLE)");
    return NULL;
#endif
    Py_BEGIN_ALLOW_THREADS
    for (;;) relax();
    Py_END_ALLOW_THREADS
    Py_RETURN_NONE;
}

static PyMethodDef methods[] = {
    {"hold", hold, METH_VARARGS, "hold(cpu): pin to cpu, SCHED_IDLE, spin on PAUSE forever (a helper process's only job)"},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef moduledef = {PyModuleDef_HEAD_INIT, "_cpu_awake", "Keep a CPU from halting (see cpu_awake.py).", -1, methods};

PyMODINIT_FUNC PyInit__cpu_awake(void) { return PyModule_Create(&moduledef); }
