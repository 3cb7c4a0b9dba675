/* FMI 2.0 co-simulation of a discrete state space, the body of a flexhex source FMU
 * (written by `flexhex fmu`; the model data above this line is generated).
 *
 *     x[k+1] = A x[k] + B u[k],   y[k] = C x[k] + D u[k],   sample period FLEXHEX_FMU_DT
 *
 * Value references: inputs u are 0 .. NU-1, outputs y are NU .. NU+NY-1 (see
 * modelDescription.xml). fmi2DoStep(t, h) advances the state by n = h / DT whole sample
 * periods with the inputs held at their last set values; h must be a whole multiple of DT
 * (to 1e-6 DT), otherwise the step is refused with fmi2Error. fmi2GetReal of an output
 * returns C x + D u for the current state and inputs (direct feedthrough). No global state:
 * any number of instances. */
#include <math.h>
#include <stddef.h>
#include <string.h>

#include "fmi2Functions.h"

#define NX FLEXHEX_FMU_NX
#define NU FLEXHEX_FMU_NU
#define NY FLEXHEX_FMU_NY

enum fx_mode { FX_INSTANTIATED, FX_INITIALIZATION, FX_STEP, FX_TERMINATED, FX_ERROR };

typedef struct {
    double x[NX];
    double u[NU];
    double time;
    enum fx_mode mode;
    int logging;
    fmi2CallbackFunctions cb;
    char name[128];
} fx_instance;

static void fx_log(fx_instance *c, fmi2Status status, const char *message)
{
    if (c != NULL && c->cb.logger != NULL) {
        c->cb.logger(c->cb.componentEnvironment, c->name, status, "logStatusError", "%s",
                     message);
    }
}

static fmi2Status fx_fail(fx_instance *c, const char *message)
{
    fx_log(c, fmi2Error, message);
    return fmi2Error;
}

static double fx_output(const fx_instance *c, size_t r)
{
    double acc = 0.0;
    size_t j;
    for (j = 0; j < NX; ++j) {
        acc = FLEXHEX_FMU_C[r][j] * c->x[j] + acc;
    }
    for (j = 0; j < NU; ++j) {
        acc = FLEXHEX_FMU_D[r][j] * c->u[j] + acc;
    }
    return acc;
}

static void fx_advance(fx_instance *c)
{
    double next[NX];
    size_t i, j;
    for (i = 0; i < NX; ++i) {
        double ax = 0.0, bu = 0.0;
        for (j = 0; j < NX; ++j) {
            ax = FLEXHEX_FMU_A[i][j] * c->x[j] + ax;
        }
        for (j = 0; j < NU; ++j) {
            bu = FLEXHEX_FMU_B[i][j] * c->u[j] + bu;
        }
        next[i] = ax + bu;
    }
    memcpy(c->x, next, sizeof next);
}

static void fx_zero(fx_instance *c)
{
    memset(c->x, 0, sizeof c->x);
    memset(c->u, 0, sizeof c->u);
    c->time = 0.0;
}

/* ---- common functions ---- */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }

const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[])
{
    (void)nCategories;
    (void)categories;
    if (c == NULL) {
        return fmi2Error;
    }
    ((fx_instance *)c)->logging = loggingOn ? 1 : 0;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation,
                              const fmi2CallbackFunctions *functions, fmi2Boolean visible,
                              fmi2Boolean loggingOn)
{
    fx_instance *c;
    (void)fmuResourceLocation;
    (void)visible;
    if (functions == NULL || functions->allocateMemory == NULL || functions->freeMemory == NULL) {
        return NULL;
    }
    if (fmuType != fmi2CoSimulation || fmuGUID == NULL || strcmp(fmuGUID, FLEXHEX_FMU_GUID) != 0) {
        if (functions->logger != NULL) {
            functions->logger(functions->componentEnvironment, instanceName, fmi2Error,
                              "logStatusError",
                              fmuType != fmi2CoSimulation
                                  ? "only co-simulation is supported"
                                  : "GUID does not match " FLEXHEX_FMU_GUID);
        }
        return NULL;
    }
    c = (fx_instance *)functions->allocateMemory(1, sizeof(fx_instance));
    if (c == NULL) {
        return NULL;
    }
    c->cb = *functions;
    c->logging = loggingOn ? 1 : 0;
    c->name[0] = '\0';
    if (instanceName != NULL) {
        strncpy(c->name, instanceName, sizeof c->name - 1);
        c->name[sizeof c->name - 1] = '\0';
    }
    fx_zero(c);
    c->mode = FX_INSTANTIATED;
    return c;
}

void fmi2FreeInstance(fmi2Component c)
{
    if (c != NULL) {
        fx_instance *fx = (fx_instance *)c;
        fmi2CallbackFreeMemory free_memory = fx->cb.freeMemory;
        free_memory(fx);
    }
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined,
                               fmi2Real stopTime)
{
    fx_instance *fx = (fx_instance *)c;
    (void)toleranceDefined;
    (void)tolerance;
    (void)stopTimeDefined;
    (void)stopTime;
    if (fx == NULL) {
        return fmi2Error;
    }
    if (fx->mode != FX_INSTANTIATED) {
        return fx_fail(fx, "fmi2SetupExperiment: only after fmi2Instantiate or fmi2Reset");
    }
    fx->time = startTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    fx_instance *fx = (fx_instance *)c;
    if (fx == NULL) {
        return fmi2Error;
    }
    if (fx->mode != FX_INSTANTIATED) {
        return fx_fail(fx, "fmi2EnterInitializationMode: only once, after instantiation");
    }
    fx->mode = FX_INITIALIZATION;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    fx_instance *fx = (fx_instance *)c;
    if (fx == NULL) {
        return fmi2Error;
    }
    if (fx->mode != FX_INITIALIZATION) {
        return fx_fail(fx, "fmi2ExitInitializationMode: not in initialization mode");
    }
    fx->mode = FX_STEP;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c)
{
    fx_instance *fx = (fx_instance *)c;
    if (fx == NULL) {
        return fmi2Error;
    }
    fx->mode = FX_TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c)
{
    fx_instance *fx = (fx_instance *)c;
    if (fx == NULL) {
        return fmi2Error;
    }
    fx_zero(fx);
    fx->mode = FX_INSTANTIATED;
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                       fmi2Real value[])
{
    fx_instance *fx = (fx_instance *)c;
    size_t k;
    if (fx == NULL || (nvr > 0 && (vr == NULL || value == NULL))) {
        return fmi2Error;
    }
    for (k = 0; k < nvr; ++k) {
        if (vr[k] < NU) {
            value[k] = fx->u[vr[k]];
        } else if (vr[k] < NU + NY) {
            value[k] = fx_output(fx, vr[k] - NU);
        } else {
            return fx_fail(fx, "fmi2GetReal: unknown value reference");
        }
    }
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Integer value[])
{
    (void)vr;
    (void)value;
    return nvr == 0 ? fmi2OK : fx_fail((fx_instance *)c, "fmi2GetInteger: no Integer variables");
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Boolean value[])
{
    (void)vr;
    (void)value;
    return nvr == 0 ? fmi2OK : fx_fail((fx_instance *)c, "fmi2GetBoolean: no Boolean variables");
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         fmi2String value[])
{
    (void)vr;
    (void)value;
    return nvr == 0 ? fmi2OK : fx_fail((fx_instance *)c, "fmi2GetString: no String variables");
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                       const fmi2Real value[])
{
    fx_instance *fx = (fx_instance *)c;
    size_t k;
    if (fx == NULL || (nvr > 0 && (vr == NULL || value == NULL))) {
        return fmi2Error;
    }
    for (k = 0; k < nvr; ++k) {
        if (vr[k] >= NU) {
            return fx_fail(fx, "fmi2SetReal: only the inputs can be set");
        }
        if (!isfinite(value[k])) {
            return fx_fail(fx, "fmi2SetReal: input is not finite");
        }
        fx->u[vr[k]] = value[k];
    }
    return fmi2OK;
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Integer value[])
{
    (void)vr;
    (void)value;
    return nvr == 0 ? fmi2OK : fx_fail((fx_instance *)c, "fmi2SetInteger: no Integer variables");
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Boolean value[])
{
    (void)vr;
    (void)value;
    return nvr == 0 ? fmi2OK : fx_fail((fx_instance *)c, "fmi2SetBoolean: no Boolean variables");
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         const fmi2String value[])
{
    (void)vr;
    (void)value;
    return nvr == 0 ? fmi2OK : fx_fail((fx_instance *)c, "fmi2SetString: no String variables");
}

/* FMU state and derivatives: not provided (canGetAndSetFMUstate="false",
 * providesDirectionalDerivative="false"). */

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    (void)FMUstate;
    return fx_fail((fx_instance *)c, "fmi2GetFMUstate: not supported");
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate)
{
    (void)FMUstate;
    return fx_fail((fx_instance *)c, "fmi2SetFMUstate: not supported");
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    (void)FMUstate;
    return fx_fail((fx_instance *)c, "fmi2FreeFMUstate: not supported");
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size)
{
    (void)FMUstate;
    (void)size;
    return fx_fail((fx_instance *)c, "fmi2SerializedFMUstateSize: not supported");
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[],
                                 size_t size)
{
    (void)FMUstate;
    (void)serializedState;
    (void)size;
    return fx_fail((fx_instance *)c, "fmi2SerializeFMUstate: not supported");
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate)
{
    (void)serializedState;
    (void)size;
    (void)FMUstate;
    return fx_fail((fx_instance *)c, "fmi2DeSerializeFMUstate: not supported");
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[],
                                        size_t nUnknown, const fmi2ValueReference vKnown_ref[],
                                        size_t nKnown, const fmi2Real dvKnown[],
                                        fmi2Real dvUnknown[])
{
    (void)vUnknown_ref;
    (void)nUnknown;
    (void)vKnown_ref;
    (void)nKnown;
    (void)dvKnown;
    (void)dvUnknown;
    return fx_fail((fx_instance *)c, "fmi2GetDirectionalDerivative: not supported");
}

/* ---- model exchange: not supported by this FMU ---- */

fmi2Status fmi2EnterEventMode(fmi2Component c)
{
    return fx_fail((fx_instance *)c, "model exchange is not supported");
}

fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *fmi2eventInfo)
{
    (void)fmi2eventInfo;
    return fx_fail((fx_instance *)c, "model exchange is not supported");
}

fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c)
{
    return fx_fail((fx_instance *)c, "model exchange is not supported");
}

fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi2Boolean *enterEventMode, fmi2Boolean *terminateSimulation)
{
    (void)noSetFMUStatePriorToCurrentPoint;
    (void)enterEventMode;
    (void)terminateSimulation;
    return fx_fail((fx_instance *)c, "model exchange is not supported");
}

fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time)
{
    (void)time;
    return fx_fail((fx_instance *)c, "model exchange is not supported");
}

fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx)
{
    (void)x;
    (void)nx;
    return fx_fail((fx_instance *)c, "model exchange is not supported");
}

fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real derivatives[], size_t nx)
{
    (void)derivatives;
    (void)nx;
    return fx_fail((fx_instance *)c, "model exchange is not supported");
}

fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real eventIndicators[], size_t ni)
{
    (void)eventIndicators;
    (void)ni;
    return fx_fail((fx_instance *)c, "model exchange is not supported");
}

fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx)
{
    (void)x;
    (void)nx;
    return fx_fail((fx_instance *)c, "model exchange is not supported");
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x_nominal[], size_t nx)
{
    (void)x_nominal;
    (void)nx;
    return fx_fail((fx_instance *)c, "model exchange is not supported");
}

/* ---- co-simulation ---- */

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[])
{
    (void)vr;
    (void)nvr;
    (void)order;
    (void)value;
    return fx_fail((fx_instance *)c, "fmi2SetRealInputDerivatives: not supported");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[])
{
    (void)vr;
    (void)nvr;
    (void)order;
    (void)value;
    return fx_fail((fx_instance *)c, "fmi2GetRealOutputDerivatives: not supported");
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                      fmi2Real communicationStepSize, fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    fx_instance *fx = (fx_instance *)c;
    double n;
    unsigned long k, steps;
    (void)currentCommunicationPoint;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (fx == NULL) {
        return fmi2Error;
    }
    if (fx->mode != FX_STEP) {
        return fx_fail(fx, "fmi2DoStep: not in step mode (call fmi2ExitInitializationMode)");
    }
    n = floor(communicationStepSize / FLEXHEX_FMU_DT + 0.5);
    if (!(communicationStepSize >= 0.0) ||
        fabs(communicationStepSize - n * FLEXHEX_FMU_DT) > 1e-6 * FLEXHEX_FMU_DT || n > 4.0e9) {
        return fx_fail(fx, "fmi2DoStep: the communication step must be a whole multiple of the "
                           "sample period FLEXHEX_FMU_DT (see DefaultExperiment stepSize)");
    }
    steps = (unsigned long)n;
    for (k = 0; k < steps; ++k) {
        fx_advance(fx);
    }
    fx->time += communicationStepSize;
    return fmi2OK;
}

fmi2Status fmi2CancelStep(fmi2Component c)
{
    return fx_fail((fx_instance *)c, "fmi2CancelStep: steps are synchronous");
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value)
{
    (void)s;
    (void)value;
    return fx_fail((fx_instance *)c, "fmi2GetStatus: steps are synchronous");
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value)
{
    fx_instance *fx = (fx_instance *)c;
    if (fx == NULL || value == NULL) {
        return fmi2Error;
    }
    if (s == fmi2LastSuccessfulTime) {
        *value = fx->time;
        return fmi2OK;
    }
    return fx_fail(fx, "fmi2GetRealStatus: only fmi2LastSuccessfulTime");
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value)
{
    (void)s;
    (void)value;
    return fx_fail((fx_instance *)c, "fmi2GetIntegerStatus: not supported");
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value)
{
    fx_instance *fx = (fx_instance *)c;
    if (fx == NULL || value == NULL) {
        return fmi2Error;
    }
    if (s == fmi2Terminated) {
        *value = fmi2False;
        return fmi2OK;
    }
    return fx_fail(fx, "fmi2GetBooleanStatus: only fmi2Terminated");
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value)
{
    (void)s;
    (void)value;
    return fx_fail((fx_instance *)c, "fmi2GetStringStatus: not supported");
}
