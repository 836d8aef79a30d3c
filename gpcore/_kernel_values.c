/* Kernel values k(r) of gpcore.kernels in one pass, with glibc's vector exp and log (libmvec).
 *
 * values(kind, r, v, out) writes k(r) for the float64 distances r (1-D or 2-D, any strides) into out
 * (float64, C-contiguous, the shape of r). kind is the index of the kernel in KINDS: ks, kp0, kp1, kgd;
 * v its hyperparameter (ls or sg). cross_values(kind, X, Y, v, out) writes k(|x_i - y_j|) for unit
 * vectors, the chordal distances computed in the same pass as gpcore.sphere.chordal_distances does
 * (the Gram formula, or the differences where r^2 < 1e-2), to rounding: its dot products sum in their
 * own order, where chordal_distances' come from a BLAS product.
 *
 * Every step is the one gpcore.kernels.Kernel.__call__ takes in numpy, in the same order and with the
 * same rounding (no fused multiply-add: setup.py builds with -ffp-contract=off; comparisons written so
 * that a NaN passes through, as numpy's minimum and maximum let it). So kp0 and kp1 are equal to the
 * numpy values bit for bit, and so is kgd at sg = 1.5 and 1.25 (exponents 1 and 0.5, which numpy's power
 * and this take as the identity and sqrt). Only exp (ks) and the power (kgd) differ: libmvec's vector exp and
 * log (four lanes where the CPU has AVX2, else two: the module's LANES) are within 4 ulp of the correctly
 * rounded result (glibc's stated bound), against numpy's scalar calls, and the power is exp(a log x)
 * (DEFINE_EXP_OR_POW gives its error). Every element goes through the vector
 * call (a short last group padded), so a value depends on its distance alone, not on where it sits.
 *
 * The module exists only where libmvec does (x86_64 with glibc): elsewhere the build fails, setup.py
 * marks the extension optional, and gpcore.kernels keeps its numpy path.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#if !defined(__x86_64__) || !defined(__GLIBC__)
#error "gpcore._kernel_values needs glibc's libmvec on x86_64; gpcore.kernels falls back to numpy"
#endif

#include <immintrin.h>

/* libmvec's entry points (x86_64 vector function ABI): two lanes (SSE2, every x86_64) and four (AVX2) */
__m128d _ZGVbN2v_exp(__m128d);
__m128d _ZGVbN2v_log(__m128d);
__m256d _ZGVdN4v_exp(__m256d);
__m256d _ZGVdN4v_log(__m256d);

/* kernel values below this in magnitude are 0 (gpcore.kernels._TINY) */
static const double TINY = 1e-30;
/* ks exponents are clamped here (gpcore.kernels._KS_MAX_EXPONENT) */
static const double KS_MAX_EXPONENT = 70.0;
/* below this r^2 the chordal distance is taken from the differences (gpcore.sphere._EXACT_R2) */
static const double EXACT_R2 = 1e-2;

enum { KS = 0, KP0 = 1, KP1 = 2, KGD = 3, KINDS = 4 };

/* x[i] = exp(x[i]) (x[i]^a = exp(a log x[i]) when with_pow) for i < m, LANES at a time with libmvec's vector
 * type VEC and its SET1/LOAD/STORE/MUL intrinsics; a short last group is padded, so that every element takes
 * the same call. One definition, two instances: two lanes (SSE2) and four (AVX2).
 *
 * The power is exp(a log x) rather than libmvec's pow, which is slower (benchmarks/bench_kernel_values.py):
 * exp and log are each within 4 ulp, so x^a carries 4 ulp of relative error plus log's 4 ulp times |a log x|. Since
 * |a log x| x^a <= 1/e, the absolute error stays below 4 ulp (x^a + 1/e) of 1 for x in [0, 1], kgd's range
 * (tests/test_kernels.py). x = 0 gives exp(-inf) = 0 and x = 1 gives exp(0) = 1 exactly, as pow does. */
#define DEFINE_EXP_OR_POW(NAME, ATTRIBUTE, LANES, VEC, SET1, LOAD, STORE, MUL, EXP, LOG)                   \
    ATTRIBUTE static void NAME(double *x, Py_ssize_t m, int with_pow, double a)                         \
    {                                                                                                   \
        const VEC va = SET1(a);                                                                         \
        double pad[LANES];                                                                              \
        for (Py_ssize_t i = 0; i < m; i += LANES) {                                                     \
            double *p = x + i;                                                                          \
            if (i + LANES > m) {                                                                        \
                for (int j = 0; j < LANES; j++)                                                         \
                    pad[j] = i + j < m ? x[i + j] : 1.0;                                                \
                p = pad;                                                                                \
            }                                                                                           \
            VEC y = LOAD(p);                                                                            \
            if (with_pow)                                                                               \
                y = MUL(va, LOG(y));                                                                    \
            STORE(p, EXP(y));                                                                           \
            if (p == pad)                                                                               \
                memcpy(x + i, pad, sizeof(double) * (m - i));                                           \
        }                                                                                               \
    }

DEFINE_EXP_OR_POW(exp_or_pow_2, , 2, __m128d, _mm_set1_pd, _mm_loadu_pd, _mm_storeu_pd, _mm_mul_pd, _ZGVbN2v_exp,
                  _ZGVbN2v_log)
DEFINE_EXP_OR_POW(exp_or_pow_4, __attribute__((target("avx2"))), 4, __m256d, _mm256_set1_pd, _mm256_loadu_pd,
                  _mm256_storeu_pd, _mm256_mul_pd, _ZGVdN4v_exp, _ZGVdN4v_log)

/* the widest of the two the CPU runs (PyInit__kernel_values), and its lane count */
static void (*exp_or_pow)(double *, Py_ssize_t, int, double) = exp_or_pow_2;
static int lanes = 2;

/* out[0:m] = k(r[0:m]) for a contiguous row r (its arithmetic loops in AVX2 where the CPU has it: the
 * same IEEE operations, so the same values, in wider registers) */
__attribute__((target_clones("avx2", "default"))) static void kernel_row(int kind, const double *r, double *out,
                                                                       Py_ssize_t m, double v)
{
    /* each loop stores every element (a select, not a branch: the flush vectorises without masked stores) */
    Py_ssize_t i;
    switch (kind) {
    case KS:
        for (i = 0; i < m; i++) {
            double q = r[i] / v;
            q = q * q;
            q = q * 0.5;
            q = (q > KS_MAX_EXPONENT) ? KS_MAX_EXPONENT : q;
            out[i] = -q;
        }
        exp_or_pow(out, m, 0, 0.0);
        for (i = 0; i < m; i++)
            out[i] = (out[i] < TINY) ? 0.0 : out[i];
        break;
    case KP0:
        for (i = 0; i < m; i++) {
            double u = 1.0 - r[i] / v;
            u = (u < 0.0) ? 0.0 : u;
            u = u * u;
            out[i] = (u < TINY) ? 0.0 : u;
        }
        break;
    case KP1:
        for (i = 0; i < m; i++) {
            double q = r[i] / v;
            double u = 1.0 - q;
            u = (u < 0.0) ? 0.0 : u;
            u = u * u;
            u = u * u;
            double t = q * 4.0;
            t = t + 1.0;
            u = u * t;
            u = (u > 1.0) ? 1.0 : u;
            out[i] = (u < TINY) ? 0.0 : u;
        }
        break;
    default: /* KGD: 1 - sg (r/2)^(2 sg - 2) */
        for (i = 0; i < m; i++)
            out[i] = r[i] * 0.5;
        /* numpy's power takes exponents 1 and 0.5 as the identity and sqrt (exact, and correctly rounded):
         * so does this, which keeps sg = 1.5 and 1.25 equal to numpy's values bit for bit */
        const double exponent = 2.0 * v - 2.0;
        if (exponent == 0.5) {
            for (i = 0; i < m; i++)
                out[i] = sqrt(out[i]);
        } else if (exponent != 1.0) {
            exp_or_pow(out, m, 1, exponent);
        }
        for (i = 0; i < m; i++) {
            double t = out[i] * v;
            double k = 1.0 - t;
            out[i] = (fabs(k) < TINY) ? 0.0 : k;
        }
        break;
    }
}

static PyObject *values(PyObject *self, PyObject *args)
{
    int kind;
    double v;
    PyObject *r_obj, *out_obj;
    if (!PyArg_ParseTuple(args, "iOdO", &kind, &r_obj, &v, &out_obj))
        return NULL;
    if (kind < 0 || kind >= KINDS) {
        PyErr_Format(PyExc_ValueError, "kind must be 0-%d (ks, kp0, kp1, kgd), got %d", KINDS - 1, kind);
        return NULL;
    }
    Py_buffer r, out;
    if (PyObject_GetBuffer(r_obj, &r, PyBUF_STRIDED_RO | PyBUF_FORMAT) < 0)
        return NULL;
    if (PyObject_GetBuffer(out_obj, &out, PyBUF_C_CONTIGUOUS | PyBUF_WRITABLE | PyBUF_FORMAT) < 0) {
        PyBuffer_Release(&r);
        return NULL;
    }
    PyObject *result = NULL;
    int same_shape = r.ndim == out.ndim;
    for (int d = 0; same_shape && d < r.ndim; d++)
        same_shape = r.shape[d] == out.shape[d];
    if (strcmp(r.format, "d") || strcmp(out.format, "d") || r.itemsize != 8 || out.itemsize != 8) {
        PyErr_SetString(PyExc_TypeError, "r and out must be float64");
    } else if (r.ndim < 1 || r.ndim > 2 || !same_shape) {
        PyErr_SetString(PyExc_ValueError, "r must be 1-D or 2-D and out of its shape");
    } else {
        Py_ssize_t rows = r.ndim == 2 ? r.shape[0] : 1, m = r.shape[r.ndim - 1];
        Py_ssize_t row_stride = r.ndim == 2 ? r.strides[0] : 0, step = r.strides[r.ndim - 1];
        double *row = step == 8 ? NULL : malloc(sizeof(double) * (m > 0 ? m : 1));
        if (step != 8 && row == NULL) {
            PyErr_NoMemory();
        } else {
            Py_BEGIN_ALLOW_THREADS
            for (Py_ssize_t s = 0; s < rows; s++) {
                const char *src = (const char *)r.buf + s * row_stride;
                if (row != NULL)
                    for (Py_ssize_t j = 0; j < m; j++)
                        row[j] = *(const double *)(src + j * step);
                kernel_row(kind, row != NULL ? row : (const double *)src, (double *)out.buf + s * m, m, v);
            }
            Py_END_ALLOW_THREADS
            free(row);
            Py_INCREF(Py_None);
            result = Py_None;
        }
    }
    PyBuffer_Release(&out);
    PyBuffer_Release(&r);
    return result;
}

/* out[0:m] = |x - y_j| for the unit vector x and the unit vectors y (coordinates yx, yy, yz): as
 * gpcore.sphere.chordal_distances, sqrt(max(0, 2 - 2 x.y)), from the differences where r^2 < EXACT_R2 */
__attribute__((target_clones("avx2", "default"))) static void distance_row(const double *x, const double *yx,
                                                                         const double *yy, const double *yz,
                                                                         double *out, Py_ssize_t m)
{
    for (Py_ssize_t j = 0; j < m; j++) {
        double g = x[0] * yx[j] + x[1] * yy[j];
        g = g + x[2] * yz[j];
        double r2 = 2.0 - 2.0 * g;
        r2 = (r2 < 0.0) ? 0.0 : r2;
        double d0 = x[0] - yx[j], d1 = x[1] - yy[j], d2 = x[2] - yz[j];
        double e2 = d0 * d0 + d1 * d1;
        e2 = e2 + d2 * d2;
        out[j] = sqrt((r2 < EXACT_R2) ? e2 : r2);
    }
}

/* a C-contiguous float64 (rows, 3) buffer, or an exception */
static int get_directions(PyObject *obj, Py_buffer *b, const char *name)
{
    if (PyObject_GetBuffer(obj, b, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT) < 0)
        return -1;
    if (strcmp(b->format, "d") || b->itemsize != 8 || b->ndim != 2 || b->shape[1] != 3) {
        PyErr_Format(PyExc_ValueError, "%s must be a C-contiguous float64 (n, 3) array", name);
        PyBuffer_Release(b);
        return -1;
    }
    return 0;
}

static PyObject *cross_values(PyObject *self, PyObject *args)
{
    int kind;
    double v;
    PyObject *x_obj, *y_obj, *out_obj;
    if (!PyArg_ParseTuple(args, "iOOdO", &kind, &x_obj, &y_obj, &v, &out_obj))
        return NULL;
    if (kind < 0 || kind >= KINDS) {
        PyErr_Format(PyExc_ValueError, "kind must be 0-%d (ks, kp0, kp1, kgd), got %d", KINDS - 1, kind);
        return NULL;
    }
    Py_buffer x, y, out;
    if (get_directions(x_obj, &x, "X") < 0)
        return NULL;
    if (get_directions(y_obj, &y, "Y") < 0) {
        PyBuffer_Release(&x);
        return NULL;
    }
    if (PyObject_GetBuffer(out_obj, &out, PyBUF_C_CONTIGUOUS | PyBUF_WRITABLE | PyBUF_FORMAT) < 0) {
        PyBuffer_Release(&y);
        PyBuffer_Release(&x);
        return NULL;
    }
    PyObject *result = NULL;
    Py_ssize_t p = x.shape[0], m = y.shape[0];
    if (strcmp(out.format, "d") || out.itemsize != 8 || out.ndim != 2 || out.shape[0] != p || out.shape[1] != m) {
        PyErr_SetString(PyExc_ValueError, "out must be a C-contiguous float64 (len(X), len(Y)) array");
    } else {
        double *coords = malloc(sizeof(double) * 3 * (m > 0 ? m : 1));
        if (coords == NULL) {
            PyErr_NoMemory();
        } else {
            const double *X = x.buf, *Y = y.buf;
            double *O = out.buf;
            Py_BEGIN_ALLOW_THREADS
            for (Py_ssize_t j = 0; j < m; j++) {
                coords[j] = Y[3 * j];
                coords[m + j] = Y[3 * j + 1];
                coords[2 * m + j] = Y[3 * j + 2];
            }
            for (Py_ssize_t i = 0; i < p; i++) {
                distance_row(X + 3 * i, coords, coords + m, coords + 2 * m, O + i * m, m);
                kernel_row(kind, O + i * m, O + i * m, m, v);
            }
            Py_END_ALLOW_THREADS
            free(coords);
            Py_INCREF(Py_None);
            result = Py_None;
        }
    }
    PyBuffer_Release(&out);
    PyBuffer_Release(&y);
    PyBuffer_Release(&x);
    return result;
}

static PyMethodDef methods[] = {
    {"values", values, METH_VARARGS,
     "values(kind, r, v, out): k(r) of kernel KINDS[kind] with hyperparameter v into out (float64, C order)."},
    {"cross_values", cross_values, METH_VARARGS,
     "cross_values(kind, X, Y, v, out): k(|x_i - y_j|) for unit vectors X (p, 3) and Y (m, 3) into out (p, m)."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "gpcore._kernel_values",
    "Kernel values in one pass with glibc's vector exp and log (see gpcore/_kernel_values.c).", -1, methods,
};

PyMODINIT_FUNC PyInit__kernel_values(void)
{
    __builtin_cpu_init();
    if (__builtin_cpu_supports("avx2")) {
        exp_or_pow = exp_or_pow_4;
        lanes = 4;
    }
    PyObject *m = PyModule_Create(&module);
    if (m == NULL)
        return NULL;
    if (PyModule_AddIntConstant(m, "LANES", lanes) < 0) {
        Py_DECREF(m);
        return NULL;
    }
    PyObject *kinds = Py_BuildValue("(ssss)", "ks", "kp0", "kp1", "kgd");
    if (kinds == NULL || PyModule_AddObject(m, "KINDS", kinds) < 0) {
        Py_XDECREF(kinds);
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
