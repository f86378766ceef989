/* The exemplary's SO(3) and S³ Exp in C: the steps of verify/exemplary/{_rotation,_trig,so3,
 * s3}.py, point by point, each + − × ÷ √ and rint as numpy does it on the batch, in the same
 * order and the same dtype (float64, or float32 with the trigonometry in float64 rounded once):
 * the same bits (checked in tests/exemplary/test_exemplary_native.py). Built with
 * -ffp-contract=off, so that no product and sum are fused, and -fno-trapping-math, so that the
 * selects may evaluate both sides and the loops run on SIMD lanes (no value changes). A point
 * whose θ is not below LARGE (or is NaN) is counted and left to the caller, which takes
 * numpy's path there (_exp_far). */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <string.h>

#define LARGE 1048576.0
static const double TWO_OVER_PI = 6.36619772367581382433e-01;
static const double P1 = 1.57079632673412561417e+00;
static const double P2 = 6.07710050630396597660e-11;
static const double P3 = 2.02226624879595063154e-21;
static const double S1 = -1.66666666666666324348e-01, S2 = 8.33333333332248946124e-03,
                    S3 = -1.98412698298579493134e-04, S4 = 2.75573137070700676789e-06,
                    S5 = -2.50507602534068634195e-08, S6 = 1.58969099521155010221e-10;
static const double C1 = 4.16666666666666019037e-02, C2 = -1.38888888888741095749e-03,
                    C3 = 2.48015872894767294178e-05, C4 = -2.75573143513906633035e-07,
                    C5 = 2.08757232129817482790e-09, C6 = -1.13596475577881948265e-11;

/* ---- _trig ---- */
static inline void two_sum(double a, double b, double *s, double *e) {
    double ss = a + b;
    double bb = ss - a;
    *e = (a - (ss - bb)) + (b - bb);
    *s = ss;
}

static inline void two_product(double a, double b, double *p, double *e) {
    const double split = 134217729.0;
    double c = a * split;
    double ah = c - (c - a);
    double al = a - ah;
    double d = b * split;
    double bh = d - (d - b);
    double bl = b - bh;
    double pp = a * b;
    *e = (((ah * bh - pp) + ah * bl) + al * bh) + al * bl;
    *p = pp;
}

/* rint(v) for 0 ≤ v < 2⁵¹ by adding and taking away 1.5·2⁵² (round to nearest even, as
 * numpy's rint; baseline x86-64 has no rounding instruction, and a call to libm's costs more
 * than the rest of the reduction) */
static inline double rint_small(double v) {
    const double magic = 6755399441055744.0;
    return (v + magic) - magic;            /* not folded: no -ffast-math */
}

static inline void reduce(double x, double dx, double *q, double *y0, double *y1) {
    double n = rint_small(x * TWO_OVER_PI);
    double r1 = x - n * P1;
    double hi, e1, e2, e3;
    two_sum(r1, -(n * P2), &hi, &e1);
    two_sum(hi, -(n * P3), &hi, &e2);
    two_sum(hi, dx, &hi, &e3);
    two_sum(hi, (e1 + e2) + e3, y0, y1);
    /* n − 4⌊n/4⌋ (numpy's steps), ⌊n/4⌋ as rint(n/4 − 3/8), exact for an integer n ≥ 0 */
    *q = n - 4 * rint_small(n * 0.25 - 0.375);
}

/* the kernels' sums before their last addition: sin = *hi + *lo (as _trig.kernel_sin) */
static inline void kernel_sin(double y0, double y1, double *hi, double *lo) {
    double z = y0 * y0;
    double v = z * y0;
    double r = S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)));
    *hi = y0;
    *lo = -((z * (0.5 * y1 - v * r) - y1) - v * S1);
}

static inline void kernel_cos(double y0, double y1, double *hi, double *lo) {
    double z = y0 * y0;
    double w = z * z;
    double r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    double hz = 0.5 * z;
    w = 1.0 - hz;
    *hi = w;
    *lo = ((1.0 - w) - hz) + (z * r - y0 * y1);
}

/* _trig.sin_cos_parts: s[0] + s[1] = sin(x + dx), c[0] + c[1] = cos(x + dx) */
static inline void sin_cos_parts(double x, double dx, double s[2], double c[2]) {
    double q, y0, y1, sh, sl, ch, cl;
    reduce(x, dx, &q, &y0, &y1);
    kernel_sin(y0, y1, &sh, &sl);
    kernel_cos(y0, y1, &ch, &cl);
    /* selects on the comparisons themselves (no integer flags), so that every lane width
     * the compiler targets can run them */
    int odd_1 = q == 1.0, odd_3 = q == 3.0;
    double sign_s = q >= 2.0 ? -1.0 : 1.0;                    /* + + − − */
    double sign_c = q == 1.0 ? -1.0 : (q == 2.0 ? -1.0 : 1.0); /* + − − + */
    s[0] = (odd_1 ? ch : (odd_3 ? ch : sh)) * sign_s;       /* s, c, s, c */
    s[1] = (odd_1 ? cl : (odd_3 ? cl : sl)) * sign_s;
    c[0] = (odd_1 ? sh : (odd_3 ? sh : ch)) * sign_c;       /* c, s, c, s */
    c[1] = (odd_1 ? sl : (odd_3 ? sl : cl)) * sign_c;
}

/* _trig.over: (num + num_lo)/(x + dx) = *hi + *lo */
static inline void over(double num, double num_lo, double x, double dx, double *hi, double *lo) {
    double h = num + num_lo, p, e;
    h = h / x;
    two_product(h, x, &p, &e);
    *lo = ((((num - p) + num_lo) - e) - h * dx) / x;
    *hi = h;
}

/* so3.exp_coefficients and s3.exp_coefficients, in float64 */
static inline void so3_coefficients(double t, double d, double *A, double *B, double *cos_) {
    double sn[2], cs[2], sh[2], ch[2], a, lo, u, p, e;
    sin_cos_parts(t, d, sn, cs);
    double cosine = cs[0] + cs[1];
    double h = t * 0.5;
    double dh = d * 0.5;
    sin_cos_parts(h, dh, sh, ch);
    over(sn[0], sn[1], t, d, &a, &lo);
    a = a + lo;
    over(sh[0], sh[1], h, dh, &u, &lo);
    two_product(u, u, &p, &e);
    lo = lo * 2;
    lo = lo * u;
    lo = lo + e;
    double b = p + lo;
    b = b * 0.5;
    *A = t > 0 ? a : 1.0; *B = t > 0 ? b : 0.5; *cos_ = cosine;
}

static inline void s3_coefficients(double t, double d, double *K, double *cos_) {
    double sn[2], cs[2], k, lo;
    double h = t * 0.5;
    sin_cos_parts(h, d * 0.5, sn, cs);
    double cosine = cs[0] + cs[1];
    over(sn[0], sn[1], h, d * 0.5, &k, &lo);
    k = k + lo;
    k = k * 0.5;
    *K = t > 0 ? k : 0.5; *cos_ = cosine;
}

#define BLOCK 256

/* Each loop three times where the compiler can target x86-64's levels: AVX-512 (x86-64-v4),
 * AVX2 (x86-64-v3) and the compiler's default; the lanes differ, never a rounding (nothing is
 * fused: -ffp-contract=off), so every variant gives the same bits. */
#if defined(__x86_64__) && defined(__GNUC__)
#define HAVE_LEVELS 1
#endif

#define T double
#define SPLIT 134217729.0
#define SQRT sqrt
#define DT _f64
#include "exemplary_levels.h"
#undef T
#undef SPLIT
#undef SQRT
#undef DT

#define T float
#define SPLIT 4097.0f
#define SQRT sqrtf
#define DT _f32
#include "exemplary_levels.h"
#undef T
#undef SPLIT
#undef SQRT
#undef DT

typedef Py_ssize_t (*loop64)(const double *, double *, Py_ssize_t);
typedef Py_ssize_t (*loop32)(const float *, float *, Py_ssize_t);

/* the levels, best first: name, whether this CPU runs it, and the loops */
struct level {
    const char *name;
    loop64 so3_64, s3_64;
    loop32 so3_32, s3_32;
};

static const struct level LEVELS[] = {
#ifdef HAVE_LEVELS
    {"x86-64-v4", so3_exp_f64_v4, s3_exp_f64_v4, so3_exp_f32_v4, s3_exp_f32_v4},
    {"x86-64-v3", so3_exp_f64_v3, s3_exp_f64_v3, so3_exp_f32_v3, s3_exp_f32_v3},
#endif
    {"default", so3_exp_f64, s3_exp_f64, so3_exp_f32, s3_exp_f32},
};
#define NLEVELS ((int)(sizeof LEVELS / sizeof LEVELS[0]))

static int runs(const char *name) {
#ifdef HAVE_LEVELS
    __builtin_cpu_init();
    if (strcmp(name, "x86-64-v4") == 0)
        return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
               __builtin_cpu_supports("avx512cd") && __builtin_cpu_supports("avx512dq") &&
               __builtin_cpu_supports("avx512vl") && runs("x86-64-v3");
    if (strcmp(name, "x86-64-v3") == 0)
        return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") &&
               __builtin_cpu_supports("bmi") && __builtin_cpu_supports("bmi2") &&
               __builtin_cpu_supports("f16c") && __builtin_cpu_supports("movbe") &&
               __builtin_cpu_supports("popcnt");
#endif
    return strcmp(name, "default") == 0;
}

/* levels() -> the names of the levels this CPU runs, best first */
static PyObject *levels(PyObject *self, PyObject *noargs) {
    (void)self; (void)noargs;
    PyObject *out = PyList_New(0);
    if (!out) return NULL;
    for (int i = 0; i < NLEVELS; i++) {
        if (!runs(LEVELS[i].name)) continue;
        PyObject *name = PyUnicode_FromString(LEVELS[i].name);
        if (!name || PyList_Append(out, name) < 0) { Py_XDECREF(name); Py_DECREF(out); return NULL; }
        Py_DECREF(name);
    }
    return out;
}

/* exp(which, phi, out, level): phi a C-contiguous (n, 3) float64 or float32 buffer, out (n, 9)
 * for SO(3) or (n, 4) for S³ of the same type, level one of levels(); returns how many points
 * were left to the caller (θ ≥ LARGE, NaN). */
static PyObject *run(PyObject *self, PyObject *args) {
    const char *which, *level_name;
    PyObject *pin, *pout;
    (void)self;
    if (!PyArg_ParseTuple(args, "sOOs", &which, &pin, &pout, &level_name)) return NULL;
    const struct level *level = NULL;
    for (int i = 0; i < NLEVELS; i++)
        if (strcmp(LEVELS[i].name, level_name) == 0 && runs(level_name)) level = &LEVELS[i];
    if (!level) {
        PyErr_Format(PyExc_ValueError, "exemplary kernel: level %s is not one this CPU runs "
                     "(levels())", level_name);
        return NULL;
    }
    int so3 = strcmp(which, "SO3") == 0, s3 = strcmp(which, "S3") == 0;
    if (!so3 && !s3) {
        PyErr_Format(PyExc_ValueError, "exemplary kernel: group %s is not SO3 or S3", which);
        return NULL;
    }
    Py_buffer in, out;
    if (PyObject_GetBuffer(pin, &in, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT) < 0) return NULL;
    if (PyObject_GetBuffer(pout, &out, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | PyBUF_WRITABLE) < 0) {
        PyBuffer_Release(&in);
        return NULL;
    }
    Py_ssize_t width = so3 ? 9 : 4, n = 0, far = -1;
    int f64 = in.itemsize == 8 && strcmp(in.format, "d") == 0;
    int f32 = in.itemsize == 4 && strcmp(in.format, "f") == 0;
    if (!(f64 || f32) || strcmp(in.format, out.format) != 0) {
        PyErr_Format(PyExc_TypeError, "exemplary kernel: phi (format %s) and out (format %s) "
                     "must both be float64 or both float32", in.format, out.format);
        goto done;
    }
    n = in.len / (3 * in.itemsize);
    if (in.len != n * 3 * in.itemsize || out.len != n * width * out.itemsize) {
        PyErr_Format(PyExc_ValueError, "exemplary kernel: phi holds %zd bytes and out %zd: "
                     "not (n, 3) and (n, %zd)", in.len, out.len, width);
        goto done;
    }
    Py_BEGIN_ALLOW_THREADS
    if (f64) far = (so3 ? level->so3_64 : level->s3_64)(in.buf, out.buf, n);
    else far = (so3 ? level->so3_32 : level->s3_32)(in.buf, out.buf, n);
    Py_END_ALLOW_THREADS
done:
    PyBuffer_Release(&in);
    PyBuffer_Release(&out);
    if (far < 0) return NULL;
    return PyLong_FromSsize_t(far);
}

static PyMethodDef methods[] = {
    {"exp", run, METH_VARARGS, "exp(group, phi, out, level) -> points left to the caller"},
    {"levels", levels, METH_NOARGS, "levels() -> the instruction-set levels this CPU runs"},
    {NULL, NULL, 0, NULL}};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_exemplarykernel",
                                    "The exemplary's SO(3) and S³ Exp in C.", -1, methods,
                                    NULL, NULL, NULL, NULL};

PyMODINIT_FUNC PyInit__exemplarykernel(void) { return PyModule_Create(&module); }
