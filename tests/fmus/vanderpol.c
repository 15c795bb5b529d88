/* Van der Pol oscillator x0' = x1, x1' = mu (1 - x0^2) x1 - x0 (dimensionless).
 * Value references: 0 mu, 1 x0 (state), 2 x1 (state), 3 der(x0), 4 der(x1), 5 y = x0 (output). */
#define NV 6
#define NX 2
#define NZ 0
static const int STATE_VR[NX] = {1, 2};
static const int DER_VR[NX] = {3, 4};
static const double START[NV] = {1000.0, 2.0, 0.0, 0.0, 0.0, 0.0};

static void calc(double *v) {
    v[3] = v[2];
    v[4] = v[0] * (1.0 - v[1] * v[1]) * v[2] - v[1];
    v[5] = v[1];
}

static void indicators(const double *v, double *z) { (void)v; (void)z; }

static int on_event(double *v, double t) { (void)v; (void)t; return 0; }

/* No time events (a negative next time) and no step events. */
static double next_time(const double *v) { (void)v; return -1.0; }
static int step_event(const double *v) { (void)v; return 0; }

static const char *step_refused(const double *v) { (void)v; return 0; }

/* d(unknown)/d(known) at the point, for fmi*GetDirectionalDerivative (offered). */
static double partial(const double *v, unsigned unknown, unsigned known) {
    if (unknown == 3) return known == 2 ? 1.0 : 0.0;
    if (unknown == 5) return known == 1 ? 1.0 : 0.0;
    if (unknown == 4) {
        if (known == 1) return -2.0 * v[0] * v[1] * v[2] - 1.0;
        if (known == 2) return v[0] * (1.0 - v[1] * v[1]);
    }
    return 0.0;
}
