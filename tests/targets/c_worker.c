/* A worker in C, written from verify/worker/PROTOCOL.md: SO(2) exp, float64.
 *
 * It exists to show that the protocol needs nothing from Python. Header parsing is minimal
 * (it finds "type", "id" and "n"), enough for the harness that drives it in the tests.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int read_exact(void *buf, size_t n) {
    return fread(buf, 1, n, stdin) == n;
}

static void send(const char *header, const void *payload, uint32_t nbytes) {
    uint32_t h = (uint32_t)strlen(header);
    unsigned char prefix[8] = {'L', 'V', 'W', 'P', h & 255, (h >> 8) & 255, (h >> 16) & 255,
                               (h >> 24) & 255};
    fwrite(prefix, 1, 8, stdout);
    fwrite(header, 1, h, stdout);
    if (nbytes) fwrite(payload, 1, nbytes, stdout);
    fflush(stdout);
}

static long field(const char *json, const char *name) {
    char key[32];
    snprintf(key, sizeof key, "\"%s\":", name);
    const char *at = strstr(json, key);
    return at ? strtol(at + strlen(key), NULL, 10) : -1;
}

int main(void) {
    send("{\"type\":\"hello\",\"protocol\":1,\"nbytes\":0,\"worker\":{\"language\":\"c\"},"
         "\"target\":{\"name\":\"c-so2\",\"version\":\"1\",\"dtypes\":[\"float64\"],"
         "\"convention\":{\"tangent_order\":\"phi_rho\",\"quaternion_order\":\"wxyz\","
         "\"sim3_matrix\":\"R_t_sinv\",\"rotation_form\":\"matrix\"},"
         "\"ops\":[{\"group\":\"SO2\",\"op\":\"exp\",\"inputs\":[1],\"output\":4}]}}",
         NULL, 0);
    for (;;) {
        unsigned char prefix[8];
        if (!read_exact(prefix, 8)) return 0; /* end of input: clean shutdown */
        uint32_t h = prefix[4] | prefix[5] << 8 | prefix[6] << 16 | (uint32_t)prefix[7] << 24;
        char *header = calloc(h + 1, 1);
        if (!header || !read_exact(header, h)) return 3;
        long nbytes = field(header, "nbytes"), id = field(header, "id"), n = field(header, "n");
        double *in = malloc(nbytes > 0 ? (size_t)nbytes : 1);
        if (!in || (nbytes > 0 && !read_exact(in, (size_t)nbytes))) return 3;
        if (strstr(header, "\"type\":\"shutdown\"")) return 0;
        double *out = malloc(n > 0 ? (size_t)n * 4 * sizeof(double) : 1);
        for (long i = 0; i < n; ++i) { /* little-endian host assumed */
            double c = cos(in[i]), s = sin(in[i]);
            out[4 * i] = c, out[4 * i + 1] = -s, out[4 * i + 2] = s, out[4 * i + 3] = c;
        }
        char reply[160];
        snprintf(reply, sizeof reply,
                 "{\"type\":\"result\",\"id\":%ld,\"dtype\":\"float64\",\"n\":%ld,\"m\":4,"
                 "\"nbytes\":%ld}", id, n, n * 32);
        send(reply, out, (uint32_t)(n * 32));
        free(header), free(in), free(out);
    }
}
