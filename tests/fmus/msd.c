/* Mass-spring-damper m x'' + c x' + k x = F (SI units).
 * Value references: 0 m (kg), 1 k (N/m), 2 c (N s/m), 3 F (N, input), 4 x (m, state),
 * 5 v (m/s, state), 6 der(x), 7 der(v), 8 y = x (m, output), 9 a = der(v) (m/s2, output),
 * 10 F_max (N): a co-simulation step with |F| > F_max is discarded. */
#define NV 11
#define NX 2
#define NZ 0
static const int STATE_VR[NX] = {4, 5};
static const int DER_VR[NX] = {6, 7};
static const double START[NV] = {1.0, 40.0, 0.8, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1e3};

static void calc(double *v) {
    v[6] = v[5];
    v[7] = (v[3] - v[2] * v[5] - v[1] * v[4]) / v[0];
    v[8] = v[4];
    v[9] = v[7];
}

static void indicators(const double *v, double *z) { (void)v; (void)z; }

static int on_event(double *v, double t) { (void)v; (void)t; return 0; }

/* No time events (a negative next time) and no step events. */
static double next_time(const double *v) { (void)v; return -1.0; }
static int step_event(const double *v) { (void)v; return 0; }

static const char *step_refused(const double *v) {
    return (v[3] > v[10] || -v[3] > v[10]) ? "the force F exceeds F_max" : 0;
}

/* d(unknown)/d(known) at the point, for fmi*GetDirectionalDerivative (the MSD offers it). */
static double partial(const double *v, unsigned unknown, unsigned known) {
    if (unknown == 6) return known == 5 ? 1.0 : 0.0;
    if (unknown == 8) return known == 4 ? 1.0 : 0.0;
    if (unknown == 7 || unknown == 9) {
        if (known == 3) return 1.0 / v[0];
        if (known == 4) return -v[1] / v[0];
        if (known == 5) return -v[2] / v[0];
    }
    return 0.0;
}
