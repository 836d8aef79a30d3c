/* The two half-turn blocks of gpcore.half_turn.half_turn_blocks in one cache-blocked pass.
 *
 * blocks(K, plus, minus) writes, for the lower triangle j <= i < h = n // 2 of a symmetric K given by
 * its lower triangle (float64, C-contiguous, (n, n)), with p(i) = n - 1 - i,
 *
 *     b = K[i, j] + K[p(j), p(i)],   c = K[p(i), j] + K[p(j), i],
 *     plus[i, j] = (b + c) * 0.5,    minus[i, j] = (b - c) * 0.5,
 *
 * into plus (C-contiguous, (n - h, n - h): for odd n the caller writes the middle row) and minus ((h, h)); nothing above the diagonal is written. These are numpy's
 * operations in half_turn_blocks one element at a time, in the same order and with the same rounding
 * (setup.py builds with -ffp-contract=off): the same values bit for bit. Every K element read lies on
 * or below the diagonal. numpy takes eight whole-matrix passes, two of them through transposes; here
 * the four reads of a tile of T x T outputs come from four T x T tiles of K.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include <string.h>

enum { T = 64 }; /* tile side: four 64 x 64 tiles of doubles (128 KiB) stay in L2 */

static void half_turn_tiles(const double *K, Py_ssize_t n, double *plus, Py_ssize_t ldp, double *minus)
{
    const Py_ssize_t h = n / 2;
    for (Py_ssize_t ti = 0; ti < h; ti += T) {
        const Py_ssize_t i1 = ti + T < h ? ti + T : h;
        for (Py_ssize_t tj = 0; tj <= ti; tj += T) {
            for (Py_ssize_t i = ti; i < i1; i++) {
                const Py_ssize_t pi = n - 1 - i, j1 = tj + T < i + 1 ? tj + T : i + 1;
                const double *Ki = K + i * n, *Kpi = K + pi * n;
                for (Py_ssize_t j = tj; j < j1; j++) {
                    const Py_ssize_t pj = n - 1 - j;
                    double b = Ki[j] + K[pj * n + pi];
                    double c = Kpi[j] + K[pj * n + i];
                    plus[i * ldp + j] = (b + c) * 0.5;
                    minus[i * h + j] = (b - c) * 0.5;
                }
            }
        }
    }
}

/* a writable C-contiguous float64 (rows, cols) buffer, or an exception */
static int get_output(PyObject *obj, Py_buffer *b, Py_ssize_t rows, Py_ssize_t cols, const char *name)
{
    if (PyObject_GetBuffer(obj, b, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | PyBUF_WRITABLE) < 0)
        return -1;
    if (strcmp(b->format, "d") || b->itemsize != 8 || b->ndim != 2 || b->shape[0] != rows || b->shape[1] != cols) {
        PyErr_Format(PyExc_ValueError, "%s must be a C-contiguous float64 (%zd, %zd) array", name, rows, cols);
        PyBuffer_Release(b);
        return -1;
    }
    return 0;
}

static PyObject *blocks(PyObject *self, PyObject *args)
{
    PyObject *k_obj, *plus_obj, *minus_obj;
    if (!PyArg_ParseTuple(args, "OOO", &k_obj, &plus_obj, &minus_obj))
        return NULL;
    Py_buffer k, plus, minus;
    if (PyObject_GetBuffer(k_obj, &k, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT) < 0)
        return NULL;
    Py_ssize_t n = k.ndim == 2 ? k.shape[0] : -1, h = n / 2;
    if (strcmp(k.format, "d") || k.itemsize != 8 || k.ndim != 2 || k.shape[1] != n || n < 2) {
        PyErr_SetString(PyExc_ValueError, "K must be a C-contiguous float64 (n, n) array, n >= 2");
        PyBuffer_Release(&k);
        return NULL;
    }
    if (get_output(plus_obj, &plus, n - h, n - h, "plus") < 0) {
        PyBuffer_Release(&k);
        return NULL;
    }
    if (get_output(minus_obj, &minus, h, h, "minus") < 0) {
        PyBuffer_Release(&plus);
        PyBuffer_Release(&k);
        return NULL;
    }
    Py_BEGIN_ALLOW_THREADS
    half_turn_tiles(k.buf, n, plus.buf, n - h, minus.buf);
    Py_END_ALLOW_THREADS
    PyBuffer_Release(&minus);
    PyBuffer_Release(&plus);
    PyBuffer_Release(&k);
    Py_RETURN_NONE;
}

static PyMethodDef methods[] = {
    {"blocks", blocks, METH_VARARGS,
     "blocks(K, plus, minus): the lower triangles of the half-turn blocks of K (see gpcore/_half_turn.c)."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "gpcore._half_turn",
    "The half-turn blocks of a kernel matrix in one cache-blocked pass (see gpcore/_half_turn.c).", -1, methods,
};

PyMODINIT_FUNC PyInit__half_turn(void) { return PyModule_Create(&module); }
