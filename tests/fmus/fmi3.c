/* FMI 3.0 model exchange and co-simulation for a model in MODEL_SOURCE (msd.c, ...):
 * every variable is a Float64 at value reference 0 .. NV-1; co-simulation integrates with
 * CS_SUBSTEPS explicit Euler steps per communication step. The functions these test
 * FMUs do not offer are in fmi3_unsupported.c. Test code for blocksim. */
#include <stdlib.h>
#include <string.h>
#include "fmi3Functions.h"
#include MODEL_SOURCE

#define CS_SUBSTEPS 10

typedef struct {
    double v[NV];
    double time;
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback log;
} Instance;

static fmi3Instance instantiate(fmi3InstanceEnvironment env, fmi3LogMessageCallback log) {
    Instance *s = calloc(1, sizeof(Instance));
    if (!s) return NULL;
    memcpy(s->v, START, sizeof(START));
    s->env = env;
    s->log = log;
    return s;
}

const char *fmi3GetVersion(void) { return fmi3Version; }
fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean on, size_t n, const fmi3String cat[]) {
    (void)c; (void)on; (void)n; (void)cat; return fmi3OK;
}
fmi3Instance fmi3InstantiateModelExchange(fmi3String name, fmi3String token, fmi3String res,
                                          fmi3Boolean visible, fmi3Boolean logging,
                                          fmi3InstanceEnvironment env, fmi3LogMessageCallback log) {
    (void)name; (void)token; (void)res; (void)visible; (void)logging;
    return instantiate(env, log);
}
fmi3Instance fmi3InstantiateCoSimulation(fmi3String name, fmi3String token, fmi3String res,
                                         fmi3Boolean visible, fmi3Boolean logging,
                                         fmi3Boolean eventMode, fmi3Boolean earlyReturn,
                                         const fmi3ValueReference req[], size_t nreq,
                                         fmi3InstanceEnvironment env, fmi3LogMessageCallback log,
                                         fmi3IntermediateUpdateCallback update) {
    (void)name; (void)token; (void)res; (void)visible; (void)logging; (void)eventMode;
    (void)earlyReturn; (void)req; (void)nreq; (void)update;
    return instantiate(env, log);
}
void fmi3FreeInstance(fmi3Instance c) { free(c); }

fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean tolDefined, fmi3Float64 tol,
                                       fmi3Float64 start, fmi3Boolean stopDefined,
                                       fmi3Float64 stop) {
    (void)tolDefined; (void)tol; (void)stopDefined; (void)stop;
    ((Instance *)c)->time = start;
    return fmi3OK;
}
fmi3Status fmi3ExitInitializationMode(fmi3Instance c) { calc(((Instance *)c)->v); return fmi3OK; }
fmi3Status fmi3EnterEventMode(fmi3Instance c) { (void)c; return fmi3OK; }
fmi3Status fmi3Terminate(fmi3Instance c) { (void)c; return fmi3OK; }
fmi3Status fmi3Reset(fmi3Instance c) {
    Instance *s = c;
    memcpy(s->v, START, sizeof(START));
    s->time = 0.0;
    return fmi3OK;
}

fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                          fmi3Float64 value[], size_t nv) {
    Instance *s = c;
    if (nv != n) return fmi3Error;
    calc(s->v);
    for (size_t i = 0; i < n; i++) {
        if (vr[i] >= NV) return fmi3Error;
        value[i] = s->v[vr[i]];
    }
    return fmi3OK;
}
fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                          const fmi3Float64 value[], size_t nv) {
    Instance *s = c;
    if (nv != n) return fmi3Error;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] >= NV) return fmi3Error;
        s->v[vr[i]] = value[i];
    }
    return fmi3OK;
}

/* Int32 and Boolean variables are held as doubles too (whole numbers, 0 or 1). */
fmi3Status fmi3GetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                        fmi3Int32 value[], size_t nv) {
    Instance *s = c;
    if (nv != n) return fmi3Error;
    calc(s->v);
    for (size_t i = 0; i < n; i++) {
        if (vr[i] >= NV) return fmi3Error;
        value[i] = (fmi3Int32)s->v[vr[i]];
    }
    return fmi3OK;
}
fmi3Status fmi3SetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                        const fmi3Int32 value[], size_t nv) {
    Instance *s = c;
    if (nv != n) return fmi3Error;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] >= NV) return fmi3Error;
        s->v[vr[i]] = (double)value[i];
    }
    return fmi3OK;
}
fmi3Status fmi3GetBoolean(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                          fmi3Boolean value[], size_t nv) {
    Instance *s = c;
    if (nv != n) return fmi3Error;
    calc(s->v);
    for (size_t i = 0; i < n; i++) {
        if (vr[i] >= NV) return fmi3Error;
        value[i] = s->v[vr[i]] != 0.0 ? fmi3True : fmi3False;
    }
    return fmi3OK;
}
fmi3Status fmi3SetBoolean(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                          const fmi3Boolean value[], size_t nv) {
    Instance *s = c;
    if (nv != n) return fmi3Error;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] >= NV) return fmi3Error;
        s->v[vr[i]] = value[i] ? 1.0 : 0.0;
    }
    return fmi3OK;
}

fmi3Status fmi3GetDirectionalDerivative(fmi3Instance c, const fmi3ValueReference unknowns[],
                                        size_t nu, const fmi3ValueReference knowns[],
                                        size_t nk, const fmi3Float64 seed[], size_t nseed,
                                        fmi3Float64 sensitivity[], size_t ns) {
    Instance *s = c;
    if (nseed != nk || ns != nu) return fmi3Error;
    calc(s->v);
    for (size_t i = 0; i < nu; i++) {
        sensitivity[i] = 0.0;
        for (size_t j = 0; j < nk; j++)
            sensitivity[i] += partial(s->v, unknowns[i], knowns[j]) * seed[j];
    }
    return fmi3OK;
}

/* ---- model exchange ---- */
fmi3Status fmi3UpdateDiscreteStates(fmi3Instance c, fmi3Boolean *needUpdate, fmi3Boolean *term,
                                    fmi3Boolean *nominalsChanged, fmi3Boolean *valuesChanged,
                                    fmi3Boolean *nextDefined, fmi3Float64 *nextTime) {
    Instance *s = c;
    int changed = on_event(s->v, s->time);
    double next = next_time(s->v);
    calc(s->v);
    *needUpdate = fmi3False;
    *term = fmi3False;
    *nominalsChanged = fmi3False;
    *valuesChanged = changed ? fmi3True : fmi3False;
    *nextDefined = next >= 0.0 ? fmi3True : fmi3False;
    *nextTime = next >= 0.0 ? next : 0.0;
    return fmi3OK;
}
fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance c) { (void)c; return fmi3OK; }
fmi3Status fmi3CompletedIntegratorStep(fmi3Instance c, fmi3Boolean noSet, fmi3Boolean *enter,
                                       fmi3Boolean *term) {
    (void)noSet;
    *enter = step_event(((Instance *)c)->v) ? fmi3True : fmi3False;
    *term = fmi3False;
    return fmi3OK;
}
fmi3Status fmi3SetTime(fmi3Instance c, fmi3Float64 t) { ((Instance *)c)->time = t; return fmi3OK; }
fmi3Status fmi3SetContinuousStates(fmi3Instance c, const fmi3Float64 x[], size_t nx) {
    Instance *s = c;
    if (nx != NX) return fmi3Error;
    for (size_t i = 0; i < nx; i++) s->v[STATE_VR[i]] = x[i];
    return fmi3OK;
}
fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance c, fmi3Float64 dx[], size_t nx) {
    Instance *s = c;
    if (nx != NX) return fmi3Error;
    calc(s->v);
    for (size_t i = 0; i < nx; i++) dx[i] = s->v[DER_VR[i]];
    return fmi3OK;
}
fmi3Status fmi3GetEventIndicators(fmi3Instance c, fmi3Float64 z[], size_t nz) {
    if (nz != NZ) return fmi3Error;
    indicators(((Instance *)c)->v, z);
    return fmi3OK;
}
fmi3Status fmi3GetContinuousStates(fmi3Instance c, fmi3Float64 x[], size_t nx) {
    Instance *s = c;
    if (nx != NX) return fmi3Error;
    for (size_t i = 0; i < nx; i++) x[i] = s->v[STATE_VR[i]];
    return fmi3OK;
}
fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance c, fmi3Float64 x[], size_t nx) {
    (void)c;
    for (size_t i = 0; i < nx; i++) x[i] = 1.0;
    return fmi3OK;
}
fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance c, size_t *n) { (void)c; *n = NZ; return fmi3OK; }
fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance c, size_t *n) { (void)c; *n = NX; return fmi3OK; }

/* ---- co-simulation ---- */
fmi3Status fmi3EnterStepMode(fmi3Instance c) { (void)c; return fmi3OK; }
fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 t, fmi3Float64 h, fmi3Boolean noSet,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminate,
                      fmi3Boolean *earlyReturn, fmi3Float64 *lastTime) {
    (void)noSet;
    Instance *s = c;
    *eventHandlingNeeded = fmi3False;
    *terminate = fmi3False;
    *earlyReturn = fmi3False;
    const char *refused = step_refused(s->v);
    if (refused) {
        if (s->log) s->log(s->env, fmi3Discard, "error", refused);
        *lastTime = t;
        return fmi3Discard;
    }
    double hs = h / CS_SUBSTEPS, dx[NX];
    for (int k = 0; k < CS_SUBSTEPS; k++) {
        calc(s->v);
        for (int i = 0; i < NX; i++) dx[i] = s->v[DER_VR[i]];
        for (int i = 0; i < NX; i++) s->v[STATE_VR[i]] += hs * dx[i];
    }
    calc(s->v);
    s->time = t + h;
    *lastTime = s->time;
    return fmi3OK;
}
