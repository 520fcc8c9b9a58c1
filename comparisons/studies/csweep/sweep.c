/*
 * A plain C frame sweep of the centroid model, the yardstick of the compiled kernel.
 *
 * Scene: an L x L lattice of unit spacing, interaction range r, a fictitious
 * frame of r layers that follows its owner at unit distance, one leader at
 * index (L-1, L-1) that moves by (0.01, 0.01) every step, no fracture. Each
 * step puts the leader at its new place, then moves the elements frame by
 * frame (frame n = Chebyshev distance n to the leader), every element of a
 * frame at once to the mean of its (2r+1)^2 - 1 neighbours as the previous
 * frame left them, and last re-places the fictitious frame.
 *
 * Deliberately naive: every neighbourhood is summed element by element, no
 * reuse between neighbours, one thread.
 *
 * Build: cc -O2 -o sweep sweep.c
 * Run:   ./sweep L r steps
 * Prints one line: L, r, steps, seconds of the time loop, element updates per
 * second (steps * L * L / seconds) and the checksum, the sum of the x and y
 * of every true element after the last step.
 */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static int clampi(int v, int lo, int hi) { return v < lo ? lo : (v > hi ? hi : v); }

int main(int argc, char **argv)
{
    if (argc != 4) {
        fprintf(stderr, "usage: %s L r steps\n", argv[0]);
        return 2;
    }
    const int n = atoi(argv[1]);
    const int r = atoi(argv[2]);
    const long nsteps = atol(argv[3]);
    if (n < 2 || r < 1 || nsteps < 1) {
        fprintf(stderr, "need L >= 2, r >= 1, steps >= 1\n");
        return 2;
    }
    const int w = n + 2 * r;                 /* padded row length */
    const int lead = n - 1;                  /* the leader sits at (lead, lead) */
    double *px = calloc((size_t)w * w, sizeof *px);
    double *py = calloc((size_t)w * w, sizeof *py);
    /* update order: true elements sorted by frame, row-major inside a frame */
    int *ui = malloc(sizeof *ui * (size_t)n * n);
    int *uj = malloc(sizeof *uj * (size_t)n * n);
    int *first = malloc(sizeof *first * (size_t)(n + 1));
    double *nx = malloc(sizeof *nx * (size_t)4 * n);
    double *ny = malloc(sizeof *ny * (size_t)4 * n);
    if (!px || !py || !ui || !uj || !first || !nx || !ny) {
        fprintf(stderr, "out of memory\n");
        return 1;
    }
    /* reference positions X = index, fictitious elements included */
    for (int a = -r; a < n + r; a++)
        for (int b = -r; b < n + r; b++) {
            px[(a + r) * w + (b + r)] = a;
            py[(a + r) * w + (b + r)] = b;
        }
    int cnt = 0;
    for (int f = 0; f < n; f++) {
        first[f] = cnt;
        for (int a = 0; a < n; a++)
            for (int b = 0; b < n; b++) {
                int da = abs(a - lead), db = abs(b - lead);
                if ((da > db ? da : db) == f) {
                    ui[cnt] = a;
                    uj[cnt] = b;
                    cnt++;
                }
            }
    }
    first[n] = cnt;
    const double mean = 1.0 / (double)((2 * r + 1) * (2 * r + 1) - 1);
    const int lp = (lead + r) * w + (lead + r);

    struct timespec start, stop;
    clock_gettime(CLOCK_MONOTONIC, &start);
    for (long t = 1; t <= nsteps; t++) {
        px[lp] = lead + 0.01 * t;
        py[lp] = lead + 0.01 * t;
        for (int f = 1; f < n; f++) {
            const int lo = first[f], hi = first[f + 1];
            for (int e = lo; e < hi; e++) {
                const int c = (ui[e] + r) * w + (uj[e] + r);
                double sx = 0.0, sy = 0.0;
                for (int da = -r; da <= r; da++)
                    for (int db = -r; db <= r; db++) {
                        sx += px[c + da * w + db];
                        sy += py[c + da * w + db];
                    }
                nx[e - lo] = (sx - px[c]) * mean;
                ny[e - lo] = (sy - py[c]) * mean;
            }
            for (int e = lo; e < hi; e++) {
                const int c = (ui[e] + r) * w + (uj[e] + r);
                px[c] = nx[e - lo];
                py[c] = ny[e - lo];
            }
        }
        for (int a = -r; a < n + r; a++)
            for (int b = -r; b < n + r; b++) {
                if (a >= 0 && a < n && b >= 0 && b < n)
                    continue;
                const int oa = clampi(a, 0, n - 1), ob = clampi(b, 0, n - 1);
                px[(a + r) * w + (b + r)] = px[(oa + r) * w + (ob + r)] + (a - oa);
                py[(a + r) * w + (b + r)] = py[(oa + r) * w + (ob + r)] + (b - ob);
            }
    }
    clock_gettime(CLOCK_MONOTONIC, &stop);
    const double secs = (double)(stop.tv_sec - start.tv_sec) + 1e-9 * (double)(stop.tv_nsec - start.tv_nsec);
    double sum = 0.0;
    for (int a = 0; a < n; a++)
        for (int b = 0; b < n; b++)
            sum += px[(a + r) * w + (b + r)] + py[(a + r) * w + (b + r)];
    printf("L=%d r=%d steps=%ld seconds=%.4f updates_per_s=%.4e checksum=%.12e\n",
           n, r, nsteps, secs, (double)nsteps * n * n / secs, sum);
    free(px); free(py); free(ui); free(uj); free(first); free(nx); free(ny);
    return 0;
}
