/* A ramp x' = level (SI units) whose slope the FMU's own clock flips at t = T, 2T, ...
 * (time events: nextEventTime), at most `limit` times (0: no limit), and which the FMU
 * resets to 0 at the first completed integrator step with x >= reset_at (step events:
 * completedIntegratorStep asks for event mode); the ramp moves while the input `run`
 * is true. Value references: 0 T (s; 0: no time events), 1 reset_at (m; 0: no step
 * events), 2 x (m, state), 3 der(x) (m/s), 4 level (m/s), 5 flips (Integer output: the
 * time events so far), 6 y = x (m, output), 7 run (Boolean input), 8 limit (Integer). */
#define NV 9
#define NX 1
#define NZ 0
static const int STATE_VR[NX] = {2};
static const int DER_VR[NX] = {3};
static const double START[NV] = {0.3, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0};

static void calc(double *v) {
    v[3] = v[7] != 0.0 ? v[4] : 0.0;
    v[6] = v[2];
}

static void indicators(const double *v, double *z) { (void)v; (void)z; }

static double next_time(const double *v) {
    int more = v[8] <= 0.0 || v[5] < v[8];
    return v[0] > 0.0 && more ? (v[5] + 1.0) * v[0] : -1.0;
}

static int step_event(const double *v) { return v[1] > 0.0 && v[2] >= v[1]; }

static int on_event(double *v, double t) {
    int changed = 0;
    double next = next_time(v);
    /* the event's time may be an ulp or so past the scheduled instant, never before it */
    if (next >= 0.0 && t >= next - 1e-12 * (1.0 + t)) {
        v[4] = -v[4];
        v[5] += 1.0;
    }
    if (step_event(v)) {
        v[2] = 0.0;
        changed = 1;
    }
    return changed;
}

static const char *step_refused(const double *v) { (void)v; return 0; }

/* Not offered (the model description says so). */
static double partial(const double *v, unsigned unknown, unsigned known) {
    (void)v; (void)unknown; (void)known; return 0.0;
}
