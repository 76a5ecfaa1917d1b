/* Timing harness for CasADi-generated C (benches/peers/README.md).
 *
 *   harness LIB.so FUNCTION INPUTS.txt OUTPUTS.txt REPS
 *
 * Loads FUNCTION from the shared library (CasADi's codegen calling convention), reads the
 * nonzeros of every input from INPUTS.txt (whitespace-separated, inputs in order), evaluates once
 * and writes the nonzeros of every output to OUTPUTS.txt (one per line, %.17g), then times the
 * call: batches of about 2 ms, REPS batches, and prints the median time per call in ns (this
 * thread's CPU time, CLOCK_THREAD_CPUTIME_ID, as railcurve's side: the machine is shared).
 */
#define _POSIX_C_SOURCE 199309L
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

typedef long long int casadi_int;
typedef int (*eval_t)(const double **, double **, casadi_int *, double *, int);
typedef int (*work_t)(casadi_int *, casadi_int *, casadi_int *, casadi_int *);
typedef const casadi_int *(*sp_t)(casadi_int);
typedef casadi_int (*n_t)(void);
typedef int (*checkout_t)(void);
typedef void (*voidf_t)(void);

static void *sym(void *lib, const char *f, const char *suffix) {
    char name[256];
    snprintf(name, sizeof name, "%s%s", f, suffix);
    void *p = dlsym(lib, name);
    if (!p) {
        fprintf(stderr, "missing symbol %s\n", name);
        exit(2);
    }
    return p;
}

/* CasADi's compact sparsity format: [nrow, ncol, 1] for a dense pattern, otherwise
 * [nrow, ncol, colind[0..=ncol], row[..]] (colind[0] = 0). */
static casadi_int nnz(const casadi_int *sp) {
    casadi_int ncol = sp[1];
    if (sp[2] == 1) return sp[0] * ncol;
    return sp[2 + ncol];
}

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

static int cmp(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int main(int argc, char **argv) {
    if (argc != 6) {
        fprintf(stderr, "usage: harness LIB.so FUNCTION INPUTS.txt OUTPUTS.txt REPS\n");
        return 2;
    }
    const char *f = argv[2];
    int reps = atoi(argv[5]);
    void *lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stderr, "%s\n", dlerror());
        return 2;
    }
    eval_t eval = (eval_t)sym(lib, f, "");
    work_t work = (work_t)sym(lib, f, "_work");
    sp_t sp_in = (sp_t)sym(lib, f, "_sparsity_in");
    sp_t sp_out = (sp_t)sym(lib, f, "_sparsity_out");
    n_t n_in = (n_t)sym(lib, f, "_n_in");
    n_t n_out = (n_t)sym(lib, f, "_n_out");
    voidf_t incref = (voidf_t)sym(lib, f, "_incref");
    checkout_t checkout = (checkout_t)sym(lib, f, "_checkout");
    incref();
    int mem = checkout();

    casadi_int sz_arg, sz_res, sz_iw, sz_w;
    work(&sz_arg, &sz_res, &sz_iw, &sz_w);
    const double **arg = calloc(sz_arg + 1, sizeof *arg);
    double **res = calloc(sz_res + 1, sizeof *res);
    casadi_int *iw = calloc(sz_iw + 1, sizeof *iw);
    double *w = calloc(sz_w + 1, sizeof *w);

    FILE *in = fopen(argv[3], "r");
    if (!in) {
        perror(argv[3]);
        return 2;
    }
    casadi_int ni = n_in(), no = n_out();
    for (casadi_int i = 0; i < ni; i++) {
        casadi_int k = nnz(sp_in(i));
        double *v = calloc(k + 1, sizeof *v);
        for (casadi_int j = 0; j < k; j++) {
            if (fscanf(in, "%lf", &v[j]) != 1) {
                fprintf(stderr, "input %lld: short\n", i);
                return 2;
            }
        }
        arg[i] = v;
    }
    fclose(in);
    casadi_int total_out = 0;
    for (casadi_int i = 0; i < no; i++) {
        casadi_int k = nnz(sp_out(i));
        res[i] = calloc(k + 1, sizeof(double));
        total_out += k;
    }
    if (eval(arg, res, iw, w, mem)) {
        fprintf(stderr, "%s failed\n", f);
        return 1;
    }
    FILE *out = fopen(argv[4], "w");
    for (casadi_int i = 0; i < no; i++) {
        casadi_int k = nnz(sp_out(i));
        for (casadi_int j = 0; j < k; j++) fprintf(out, "%.17g\n", res[i][j]);
    }
    fclose(out);

    /* Calibrate a batch of about 2 ms, then time REPS batches. */
    long batch = 1;
    for (;;) {
        double t = now();
        for (long b = 0; b < batch; b++) eval(arg, res, iw, w, mem);
        if (now() - t > 2e-3 || batch >= (1L << 24)) break;
        batch *= 2;
    }
    double *times = calloc(reps, sizeof *times);
    volatile double sink = 0.0;
    for (int r = 0; r < reps; r++) {
        double t = now();
        for (long b = 0; b < batch; b++) {
            eval(arg, res, iw, w, mem);
            sink += res[0][0];
        }
        times[r] = (now() - t) * 1e9 / batch;
    }
    qsort(times, reps, sizeof *times, cmp);
    printf("%.3f\n", times[reps / 2]);
    (void)sink;
    (void)total_out;
    return 0;
}
