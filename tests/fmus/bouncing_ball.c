/* A ball falling under gravity and bouncing with restitution e (SI units).
 * Value references: 0 g (m/s2), 1 e (1), 2 h (m, state), 3 v (m/s, state), 4 der(h),
 * 5 der(v), 6 height = h (m, output). Event indicator: h; at an impact v := -e v. */
#define NV 7
#define NX 2
#define NZ 1
static const int STATE_VR[NX] = {2, 3};
static const int DER_VR[NX] = {4, 5};
static const double START[NV] = {9.81, 0.7, 1.0, 0.0, 0.0, 0.0, 0.0};

static void calc(double *v) {
    v[4] = v[3];
    v[5] = -v[0];
    v[6] = v[2];
}

static void indicators(const double *v, double *z) { z[0] = v[2]; }

static int on_event(double *v, double t) {
    (void)t;
    if (v[2] <= 0.0 && v[3] < 0.0) {   /* an impact, not the ball leaving the floor */
        v[3] = -v[1] * v[3];
        return 1;
    }
    return 0;
}

/* No time events (a negative next time) and no step events. */
static double next_time(const double *v) { (void)v; return -1.0; }
static int step_event(const double *v) { (void)v; return 0; }

static const char *step_refused(const double *v) { (void)v; return 0; }

/* Not offered (the model description says so). */
static double partial(const double *v, unsigned unknown, unsigned known) {
    (void)v; (void)unknown; (void)known; return 0.0;
}
