/* Straight-line programs on Arb balls, run for a batch of points in C.
 *
 * The certified reference's closed forms (reference.precise.compile.Program: the derived
 * sympy expressions, shared subexpressions once) are translated by reference.precise.native
 * into a tape of instructions over ball slots; this module runs the tape once per point at a
 * given working precision and hands each output ball over as Python's ball.split_all does:
 * hi = fl(mid), lo = fl(mid(ball - hi)), rad = an upper bound of rad(ball - hi), so that
 * |exact - (hi + lo)| <= rad + the rounding of lo. Certification (decided, tight, Ziv's
 * precision loop) stays in reference.precise.certify, on these floats, exactly as for the
 * Python path; what the floats cannot decide there is handed back to the Python path.
 *
 * Tape: int32 instructions of five fields (op, dst, a, b, extra); extra is a precision offset
 * in bits (the coefficients' closed forms run with guard bits). The prologue runs once per
 * call (constants), the body once per point. Ops mirror python-flint's arithmetic on arb:
 * ADD/SUB/MUL/DIV at the instruction's precision, SIN_COS (dst sin, b cos), POW_UI (b the
 * exponent), ROUND (arb_set_round: Python's +x), SERIES (the exact Taylor series of a
 * coefficient with its Cauchy tail, reference.precise.taylor.evaluate), JUMP_IF_LARGE (unless
 * |slot a| <= 2^-6 for every point of the ball, go to dst: coeffs.at's choice of the series).
 *
 * Built by `make native` against Debian's Arb (libflint-arb-dev); optional: without it the
 * Python path runs.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <string.h>
#include <arb.h>

enum {
    OP_ADD = 1, OP_SUB, OP_MUL, OP_DIV, OP_NEG, OP_SQRT, OP_RSQRT, OP_INV, OP_POW_UI, OP_POW,
    OP_SIN_COS, OP_EXP, OP_LOG, OP_ATAN, OP_TAN, OP_COT, OP_SINH, OP_COSH, OP_TANH, OP_COTH,
    OP_ROUND, OP_CONST, OP_PI, OP_JUMP_IF_LARGE, OP_JUMP, OP_SERIES, OP_COPY
};

#define FIELDS 5

typedef struct {
    int even;
    slong order;  /* c_0 .. c_order */
    arb_ptr cs;
    arb_t m;      /* Cauchy bound M (an upper bound, exact) */
} series_t;

typedef struct {
    const int32_t *code;
    Py_ssize_t len;
} tape_t;

static int read_tape(PyObject *obj, Py_buffer *view, tape_t *tape, Py_ssize_t nslots) {
    if (PyObject_GetBuffer(obj, view, PyBUF_SIMPLE) < 0)
        return -1;
    if (view->len % (FIELDS * sizeof(int32_t)) != 0) {
        PyBuffer_Release(view);
        PyErr_SetString(PyExc_ValueError, "tape length is not a multiple of 5 int32");
        return -1;
    }
    tape->code = (const int32_t *) view->buf;
    tape->len = view->len / (FIELDS * sizeof(int32_t));
    for (Py_ssize_t k = 0; k < tape->len; k++) {
        const int32_t *in = tape->code + FIELDS * k;
        int op = in[0];
        if (op < OP_ADD || op > OP_COPY || in[1] < 0 || in[2] < 0 || in[3] < 0 || in[4] < 0
            || ((op != OP_JUMP && op != OP_JUMP_IF_LARGE) && in[1] >= nslots)
            || ((op == OP_JUMP || op == OP_JUMP_IF_LARGE) && in[1] > tape->len)
            || (op != OP_CONST && op != OP_JUMP && in[2] >= nslots)
            || ((op == OP_ADD || op == OP_SUB || op == OP_MUL || op == OP_DIV || op == OP_POW
                 || op == OP_SIN_COS) && in[3] >= nslots)) {
            PyBuffer_Release(view);
            PyErr_Format(PyExc_ValueError, "bad instruction %zd (op %d)", k, op);
            return -1;
        }
    }
    return 0;
}

static const double R_MAX = 0.015625; /* 2^-6: reference.precise.taylor.R_MAX */

static void series_eval(arb_t out, const arb_t theta, const series_t *s, slong bits,
                        arb_t t2, arb_t q, arb_t tmp, arf_t upper) {
    arb_get_abs_ubound_arf(upper, theta, bits);
    if (arf_is_zero(upper)) {
        arb_set(out, s->cs + 0);
        return;
    }
    double rf = arf_get_d(upper, ARF_RND_NEAR);
    double log_r = rf > 0 ? log2(rf) : -1075.0;
    slong need = (slong) ceil((double) (bits + 8) / -log_r);
    slong n = s->order < need ? s->order : need;
    if (s->even) {
        arb_mul(t2, theta, theta, bits);
        slong top = n - (n % 2);  /* the last even index <= n */
        arb_set(out, s->cs + top);
        for (slong k = top - 2; k >= 0; k -= 2) {
            arb_mul(out, out, t2, bits);
            arb_add(out, out, s->cs + k, bits);
        }
    } else {
        arb_set(out, s->cs + n);
        for (slong k = n - 1; k >= 0; k--) {
            arb_mul(out, out, theta, bits);
            arb_add(out, out, s->cs + k, bits);
        }
    }
    /* tail = M q^(n+1) / (1 - q), q = r / RHO with RHO = 1 */
    arb_set_arf(q, upper);
    arb_pow_ui(tmp, q, (ulong) (n + 1), bits);
    arb_mul(tmp, tmp, s->m, bits);
    arb_sub_si(q, q, 1, bits);
    arb_neg(q, q);
    arb_div(tmp, tmp, q, bits);
    arb_get_abs_ubound_arf(upper, tmp, bits);
    arb_add_error_arf(out, upper);
}

static void run_tape(const tape_t *t, arb_ptr s, slong prec, const series_t *series,
                     arb_t t2, arb_t q, arb_t tmp, arf_t upper, arb_t rmax) {
    Py_ssize_t pc = 0;
    while (pc < t->len) {
        const int32_t *in = t->code + FIELDS * pc;
        slong p = prec + in[4];
        arb_ptr d = s + in[1];
        pc++;
        switch (in[0]) {
        case OP_ADD: arb_add(d, s + in[2], s + in[3], p); break;
        case OP_SUB: arb_sub(d, s + in[2], s + in[3], p); break;
        case OP_MUL: arb_mul(d, s + in[2], s + in[3], p); break;
        case OP_DIV: arb_div(d, s + in[2], s + in[3], p); break;
        case OP_NEG: arb_neg(d, s + in[2]); break;
        case OP_SQRT: arb_sqrt(d, s + in[2], p); break;
        case OP_RSQRT: arb_rsqrt(d, s + in[2], p); break;
        case OP_INV: arb_inv(d, s + in[2], p); break;
        case OP_POW_UI: arb_pow_ui(d, s + in[2], (ulong) in[3], p); break;
        case OP_POW: arb_pow(d, s + in[2], s + in[3], p); break;
        case OP_SIN_COS: arb_sin_cos(d, s + in[3], s + in[2], p); break;
        case OP_EXP: arb_exp(d, s + in[2], p); break;
        case OP_LOG: arb_log(d, s + in[2], p); break;
        case OP_ATAN: arb_atan(d, s + in[2], p); break;
        case OP_TAN: arb_tan(d, s + in[2], p); break;
        case OP_COT: arb_cot(d, s + in[2], p); break;
        case OP_SINH: arb_sinh(d, s + in[2], p); break;
        case OP_COSH: arb_cosh(d, s + in[2], p); break;
        case OP_TANH: arb_tanh(d, s + in[2], p); break;
        case OP_COTH: arb_coth(d, s + in[2], p); break;
        case OP_ROUND: arb_set_round(d, s + in[2], p); break;
        case OP_COPY: arb_set(d, s + in[2]); break;
        case OP_SERIES: series_eval(d, s + in[2], series + in[3], p, t2, q, tmp, upper); break;
        case OP_JUMP: pc = in[1]; break;
        case OP_JUMP_IF_LARGE:
            arb_abs(tmp, s + in[2]);
            if (!arb_le(tmp, rmax))
                pc = in[1];
            break;
        default: break; /* constants are prologue-only; validated on entry */
        }
    }
}

/* Returns whether the ball is exactly the float hi (an exact ball, hi + lo exact, lo = 0). */
static int split(const arb_t b, double *hi, double *lo, double *rad, arb_t rest, arb_t h,
                 slong prec) {
    if (!arb_is_finite(b)) {
        *hi = NAN; *lo = 0.0; *rad = INFINITY;
        return 0;
    }
    double x = arf_get_d(arb_midref(b), ARF_RND_NEAR);
    if (!isfinite(x)) {
        *hi = x; *lo = 0.0; *rad = INFINITY;
        return 0;
    }
    arb_set_d(h, x);
    arb_sub(rest, b, h, prec);
    *hi = x;
    *lo = arf_get_d(arb_midref(rest), ARF_RND_NEAR);
    /* an upper bound as a double (mag_get_d clamps radii below 2^-1000 to 2^-1000): the
     * radius rounded up, the smallest subnormal for one below the float range */
    arf_t up;
    arf_init(up);
    arf_set_mag(up, arb_radref(rest));
    double r = arf_get_d(up, ARF_RND_UP);
    arf_clear(up);
    if (r == 0.0 && !mag_is_zero(arb_radref(rest)))
        r = 5e-324;
    *rad = r;
    return arb_is_exact(b) && arb_is_zero(rest);
}

static int writable(PyObject *obj, Py_buffer *view, Py_ssize_t want, const char *name) {
    if (PyObject_GetBuffer(obj, view, PyBUF_WRITABLE | PyBUF_C_CONTIGUOUS) < 0)
        return -1;
    if (view->len != want * (Py_ssize_t) sizeof(double)) {
        PyBuffer_Release(view);
        PyErr_Format(PyExc_ValueError, "%s holds %zd bytes; expected %zd doubles", name,
                     view->len, want);
        return -1;
    }
    return 0;
}

/* run(prologue, body, nslots, constants, series, inputs, ninputs, outputs, prec,
 *     hi, lo, rad, exact, digits) -> list of decimal strings (digits > 0) or None
 *   exact (uint8, n * outputs): the ball is exactly the float hi
 *   constants: sequence of (p: str, q: str), q "0" meaning pi; prologue CONST a = index
 *   series: sequence of (even: bool, m: float (an upper bound), coefficients: sequence of
 *           "p/q" strings c_0..c_order)
 *   inputs: float64 buffer of n * ninputs (slots 0 .. ninputs-1); outputs: int32 slots */
static PyObject *kernel_run(PyObject *self, PyObject *args) {
    (void) self;
    PyObject *prologue_o, *body_o, *consts_o, *series_o, *inputs_o, *outputs_o, *hi_o, *lo_o,
        *rad_o, *exact_o;
    Py_ssize_t nslots, ninputs;
    long prec_l;
    int digits;
    if (!PyArg_ParseTuple(args, "OOnOOOnOlOOOOi", &prologue_o, &body_o, &nslots, &consts_o,
                          &series_o, &inputs_o, &ninputs, &outputs_o, &prec_l, &hi_o, &lo_o,
                          &rad_o, &exact_o, &digits))
        return NULL;
    if (nslots <= 0 || ninputs < 0 || ninputs > nslots || prec_l < 2 || prec_l > 1 << 24) {
        PyErr_SetString(PyExc_ValueError, "bad slot count, input count or precision");
        return NULL;
    }
    slong prec = (slong) prec_l;
    Py_buffer pv, bv, iv, ov, hv, lv, rv, ev;
    tape_t prologue, body;
    if (read_tape(prologue_o, &pv, &prologue, nslots) < 0)
        return NULL;
    if (read_tape(body_o, &bv, &body, nslots) < 0) {
        PyBuffer_Release(&pv);
        return NULL;
    }
    PyObject *result = NULL;
    arb_ptr slots = NULL;
    series_t *series = NULL;
    Py_ssize_t nseries = 0, nconsts = 0;
    char **text = NULL;
    int have_i = 0, have_o = 0, have_h = 0, have_l = 0, have_r = 0, have_e = 0;
    if (PyObject_GetBuffer(inputs_o, &iv, PyBUF_C_CONTIGUOUS) < 0) goto done;
    have_i = 1;
    if (PyObject_GetBuffer(outputs_o, &ov, PyBUF_SIMPLE) < 0) goto done;
    have_o = 1;
    if (iv.len % sizeof(double) || ov.len % sizeof(int32_t)
        || (ninputs && (iv.len / (Py_ssize_t) sizeof(double)) % ninputs)) {
        PyErr_SetString(PyExc_ValueError, "inputs or outputs of the wrong size");
        goto done;
    }
    Py_ssize_t n = ninputs ? iv.len / (Py_ssize_t) sizeof(double) / ninputs : 0;
    Py_ssize_t m = ov.len / (Py_ssize_t) sizeof(int32_t);
    const double *x = (const double *) iv.buf;
    const int32_t *outs = (const int32_t *) ov.buf;
    for (Py_ssize_t j = 0; j < m; j++)
        if (outs[j] < 0 || outs[j] >= nslots) {
            PyErr_SetString(PyExc_ValueError, "output slot out of range");
            goto done;
        }
    if (writable(hi_o, &hv, n * m, "hi") < 0) goto done;
    have_h = 1;
    if (writable(lo_o, &lv, n * m, "lo") < 0) goto done;
    have_l = 1;
    if (writable(rad_o, &rv, n * m, "rad") < 0) goto done;
    have_r = 1;
    if (PyObject_GetBuffer(exact_o, &ev, PyBUF_WRITABLE | PyBUF_C_CONTIGUOUS) < 0) goto done;
    have_e = 1;
    if (ev.len != n * m) {
        PyErr_SetString(PyExc_ValueError, "exact holds the wrong number of bytes");
        goto done;
    }

    slots = _arb_vec_init(nslots);
    /* constants */
    nconsts = PySequence_Size(consts_o);
    if (nconsts < 0) goto done;
    for (Py_ssize_t k = 0; k < prologue.len; k++) {
        const int32_t *in = prologue.code + FIELDS * k;
        if (in[0] != OP_CONST || in[2] >= nconsts) {
            PyErr_SetString(PyExc_ValueError, "the prologue holds only constants");
            goto done;
        }
        PyObject *pair = PySequence_GetItem(consts_o, in[2]);
        if (!pair) goto done;
        const char *ps, *qs;
        if (!PyArg_ParseTuple(pair, "ss", &ps, &qs)) { Py_DECREF(pair); goto done; }
        fmpz_t P, Q;
        fmpz_init(P); fmpz_init(Q);
        int bad = fmpz_set_str(P, ps, 10) || fmpz_set_str(Q, qs, 10);
        slong p = prec + in[4];
        if (!bad) {
            if (fmpz_is_zero(Q))
                arb_const_pi(slots + in[1], p);
            else {
                arb_set_fmpz(slots + in[1], P);
                arb_div_fmpz(slots + in[1], slots + in[1], Q, p);
            }
        }
        fmpz_clear(P); fmpz_clear(Q);
        Py_DECREF(pair);
        if (bad) { PyErr_SetString(PyExc_ValueError, "constant is not an integer pair"); goto done; }
    }
    /* series */
    nseries = PySequence_Size(series_o);
    if (nseries < 0) goto done;
    series = (series_t *) calloc(nseries ? nseries : 1, sizeof(series_t));
    for (Py_ssize_t k = 0; k < nseries; k++) {
        PyObject *entry = PySequence_GetItem(series_o, k);
        if (!entry) goto done;
        int even;
        double mbound;
        PyObject *cs;
        if (!PyArg_ParseTuple(entry, "pdO", &even, &mbound, &cs)) { Py_DECREF(entry); goto done; }
        Py_ssize_t len = PySequence_Size(cs);
        if (len < 1 || !(mbound >= 0) || !isfinite(mbound)) {
            Py_DECREF(entry);
            PyErr_SetString(PyExc_ValueError, "series needs coefficients and a finite bound");
            goto done;
        }
        series[k].even = even;
        series[k].order = len - 1;
        series[k].cs = _arb_vec_init(len);
        arb_init(series[k].m);
        arb_set_d(series[k].m, mbound);
        for (Py_ssize_t c = 0; c < len; c++) {
            PyObject *item = PySequence_GetItem(cs, c);
            const char *str = item ? PyUnicode_AsUTF8(item) : NULL;
            fmpq_t r;
            fmpq_init(r);
            int bad = !str || fmpq_set_str(r, str, 10);
            if (!bad)
                arb_fmpz_div_fmpz(series[k].cs + c, fmpq_numref(r), fmpq_denref(r), prec);
            fmpq_clear(r);
            Py_XDECREF(item);
            if (bad) {
                Py_DECREF(entry);
                if (!PyErr_Occurred())
                    PyErr_SetString(PyExc_ValueError, "series coefficient is not a rational");
                goto done;
            }
        }
        Py_DECREF(entry);
    }
    for (Py_ssize_t k = 0; k < body.len; k++) {
        const int32_t *in = body.code + FIELDS * k;
        if (in[0] == OP_SERIES && in[3] >= nseries) {
            PyErr_SetString(PyExc_ValueError, "series index out of range");
            goto done;
        }
        if (in[0] == OP_CONST || in[0] == OP_PI) {
            PyErr_SetString(PyExc_ValueError, "constants belong in the prologue");
            goto done;
        }
    }
    if (digits > 0) {
        text = (char **) calloc(n * m > 0 ? n * m : 1, sizeof(char *));
        if (!text) { PyErr_NoMemory(); goto done; }
    }
    double *hi = (double *) hv.buf, *lo = (double *) lv.buf, *rad = (double *) rv.buf;
    unsigned char *exact = (unsigned char *) ev.buf;
    Py_BEGIN_ALLOW_THREADS
    arb_t t2, q, tmp, rest, h, rmax;
    arf_t upper;
    arb_init(t2); arb_init(q); arb_init(tmp); arb_init(rest); arb_init(h); arb_init(rmax);
    arf_init(upper);
    arb_set_d(rmax, R_MAX);
    for (Py_ssize_t i = 0; i < n; i++) {
        for (Py_ssize_t k = 0; k < ninputs; k++)
            arb_set_d(slots + k, x[i * ninputs + k]);
        run_tape(&body, slots, prec, series, t2, q, tmp, upper, rmax);
        for (Py_ssize_t j = 0; j < m; j++) {
            arb_srcptr b = slots + outs[j];
            exact[i * m + j] = (unsigned char) split(b, hi + i * m + j, lo + i * m + j,
                                                     rad + i * m + j, rest, h, prec);
            if (text) {
                if (arb_contains_zero(b))
                    text[i * m + j] = NULL;
                else {
                    arb_set_arf(tmp, arb_midref(b));
                    text[i * m + j] = arb_get_str(tmp, digits, ARB_STR_NO_RADIUS | ARB_STR_MORE);
                }
            }
        }
    }
    arb_clear(t2); arb_clear(q); arb_clear(tmp); arb_clear(rest); arb_clear(h); arb_clear(rmax);
    arf_clear(upper);
    Py_END_ALLOW_THREADS
    if (text) {
        result = PyList_New(n * m);
        if (!result) goto done;
        for (Py_ssize_t k = 0; k < n * m; k++) {
            PyObject *str = PyUnicode_FromString(text[k] ? text[k] : "0");
            if (!str) { Py_CLEAR(result); goto done; }
            PyList_SET_ITEM(result, k, str);
        }
    } else {
        result = Py_None;
        Py_INCREF(result);
    }
done:
    if (text) {
        for (Py_ssize_t k = 0; have_o && k < (ov.len / (Py_ssize_t) sizeof(int32_t))
             * (ninputs ? iv.len / (Py_ssize_t) sizeof(double) / ninputs : 0); k++)
            flint_free(text[k]);
        free(text);
    }
    if (series) {
        for (Py_ssize_t k = 0; k < nseries; k++)
            if (series[k].cs) {
                _arb_vec_clear(series[k].cs, series[k].order + 1);
                arb_clear(series[k].m);
            }
        free(series);
    }
    if (slots) _arb_vec_clear(slots, nslots);
    if (have_e) PyBuffer_Release(&ev);
    if (have_r) PyBuffer_Release(&rv);
    if (have_l) PyBuffer_Release(&lv);
    if (have_h) PyBuffer_Release(&hv);
    if (have_o) PyBuffer_Release(&ov);
    if (have_i) PyBuffer_Release(&iv);
    PyBuffer_Release(&bv);
    PyBuffer_Release(&pv);
    return result;
}

static PyObject *kernel_version(PyObject *self, PyObject *noargs) {
    (void) self;
    (void) noargs;
    return Py_BuildValue("ss", arb_version, flint_version);
}

static PyMethodDef methods[] = {
    {"run", kernel_run, METH_VARARGS, "Run a ball tape over a batch of points."},
    {"version", kernel_version, METH_NOARGS, "(Arb version, FLINT version) linked."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_arbkernel", NULL, -1, methods,
                                     NULL, NULL, NULL, NULL};

PyMODINIT_FUNC PyInit__arbkernel(void) { return PyModule_Create(&module); }
