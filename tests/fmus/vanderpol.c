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

static int on_event(double *v) { (void)v; return 0; }

static const char *step_refused(const double *v) { (void)v; return 0; }

/* Not offered (the model description says so). */
static double partial(const double *v, unsigned unknown, unsigned known) {
    (void)v; (void)unknown; (void)known; return 0.0;
}
