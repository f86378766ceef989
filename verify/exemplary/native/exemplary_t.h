/* The steps of exemplarykernel.c that run in the dtype T (float64 or float32): θ and δ
 * (_rotation.norm3_split) and the entries of the result (polynomial_in_phi, s3.exp). Included
 * once per dtype and instruction set with T, SPLIT (Dekker's, as _rotation._SPLIT), SQRT,
 * F(name) and TARGET (the function attribute that names the instruction set) defined. */

static inline void F(two_square)(T a, T *p, T *e) {
    T t = a * SPLIT;
    T u = t - a;
    T ah = t - u;
    T al = a - ah;
    *p = a * a;
    T ee = ah * ah;
    ee = ee - *p;
    T m = ah * al;
    m = m * (T)2;
    ee = ee + m;
    T l2 = al * al;
    *e = ee + l2;
}

static inline void F(two_sum_into)(T a, T b, T *s, T *f) {
    T t = a + b;
    T bb = t - a;
    T u = t - bb;
    u = a - u;
    T ff = b - bb;
    *f = u + ff;
    *s = t;
}

static inline void F(norm3_split)(T x, T y, T z, T *theta, T *delta) {
    T p0, e0, p1, e1, p2, e2, s, f1, f2, t2, te;
    F(two_square)(x, &p0, &e0);
    F(two_square)(y, &p1, &e1);
    F(two_square)(z, &p2, &e2);
    F(two_sum_into)(p0, p1, &s, &f1);
    F(two_sum_into)(s, p2, &s, &f2);
    T err = e0 + e1;
    e2 = e2 + f1;
    err = err + e2;
    err = err + f2;
    T th = SQRT(s);
    F(two_square)(th, &t2, &te);
    T d = s - t2;
    d = d - te;
    d = d + err;
    T tt = th * (T)2;
    d = d / tt;
    *delta = th > 0 ? d : (T)0;
    *theta = th;
}

/* SO(3): a block of points at a time. The components are first copied into columns; the main
 * loop has no branch (every choice a select) and no call, and reads and writes columns, so the
 * compiler runs it on SIMD lanes; the last loop interleaves the entries into the rows of out. A far point (θ ≥ LARGE, NaN) is
 * computed like any other and counted: the caller overwrites its row. */
TARGET static Py_ssize_t F(so3_exp)(const T *phi, T *out, Py_ssize_t n) {
    Py_ssize_t far = 0;
    T c[3][BLOCK], m[9][BLOCK];
    T left[BLOCK];                      /* 1 at a far point: a flag as wide as the lanes */
    for (Py_ssize_t b0 = 0; b0 < n; b0 += BLOCK) {
        int len = n - b0 < BLOCK ? (int)(n - b0) : BLOCK;
        const T *v = phi + 3 * b0;
        for (int i = 0; i < len; i++)
            for (int k = 0; k < 3; k++) c[k][i] = v[3 * i + k];
        for (int i = 0; i < len; i++) {
            T x = c[0][i], y = c[1][i], z = c[2][i];
            T th, de;
            F(norm3_split)(x, y, z, &th, &de);
            left[i] = th < LARGE ? (T)0 : (T)1;
            double A, B, Cs;
            so3_coefficients((double)th, (double)de, &A, &B, &Cs);
            T a = (T)A, b = (T)B, cs = (T)Cs;
            T xx = x * x, yy = y * y, zz = z * z;
            T rest, t, u;
            /* the diagonal: outer + c2 φ_i² where φ_i² < the rest, else c0 − c2·rest */
            rest = yy + zz; t = b * rest; t = (T)1 - t; u = b * xx; u = u + cs;
            m[0][i] = xx < rest ? u : t;
            rest = xx + zz; t = b * rest; t = (T)1 - t; u = b * yy; u = u + cs;
            m[4][i] = yy < rest ? u : t;
            rest = xx + yy; t = b * rest; t = (T)1 - t; u = b * zz; u = u + cs;
            m[8][i] = zz < rest ? u : t;
            /* the pairs c2·(ab) ± c1·c */
            t = x * y; t = t * b; u = a * z; m[3][i] = t + u; m[1][i] = t - u;
            t = x * z; t = t * b; u = a * y; m[2][i] = t + u; m[6][i] = t - u;
            t = y * z; t = t * b; u = a * x; m[7][i] = t + u; m[5][i] = t - u;
        }
        T *o = out + 9 * b0;
        for (int i = 0; i < len; i++) {
            far += left[i] != 0;
            for (int k = 0; k < 9; k++) o[9 * i + k] = m[k][i];
        }
    }
    return far;
}

/* S³: q = (cos h, ½A(h) φ), in blocks as SO(3) */
TARGET static Py_ssize_t F(s3_exp)(const T *phi, T *out, Py_ssize_t n) {
    Py_ssize_t far = 0;
    T c[3][BLOCK], m[4][BLOCK], left[BLOCK];
    for (Py_ssize_t b0 = 0; b0 < n; b0 += BLOCK) {
        int len = n - b0 < BLOCK ? (int)(n - b0) : BLOCK;
        const T *v = phi + 3 * b0;
        for (int i = 0; i < len; i++)
            for (int k = 0; k < 3; k++) c[k][i] = v[3 * i + k];
        for (int i = 0; i < len; i++) {
            T x = c[0][i], y = c[1][i], z = c[2][i];
            T th, de;
            F(norm3_split)(x, y, z, &th, &de);
            left[i] = th < LARGE ? (T)0 : (T)1;
            double K, Cs;
            s3_coefficients((double)th, (double)de, &K, &Cs);
            T k = (T)K;
            m[0][i] = (T)Cs;
            m[1][i] = x * k; m[2][i] = y * k; m[3][i] = z * k;
        }
        T *o = out + 4 * b0;
        for (int i = 0; i < len; i++) {
            far += left[i] != 0;
            for (int k = 0; k < 4; k++) o[4 * i + k] = m[k][i];
        }
    }
    return far;
}
