/* Prints the sizes, alignments, offsets and constants of the FMI 2.0 C types as the standard's
 * own headers define them, one `name value` per line, for fmi2/tests/c_layout.rs to compare
 * with the Rust transcription in fmi2/src/ffi.rs. */
#include <stddef.h>
#include <stdio.h>

#include "fmi2Functions.h"

#define SHOW(name, value) printf("%s %lu\n", name, (unsigned long)(value))

int main(void) {
    SHOW("size fmi2CallbackFunctions", sizeof(fmi2CallbackFunctions));
    SHOW("align fmi2CallbackFunctions", _Alignof(fmi2CallbackFunctions));
    SHOW("offset logger", offsetof(fmi2CallbackFunctions, logger));
    SHOW("offset allocateMemory", offsetof(fmi2CallbackFunctions, allocateMemory));
    SHOW("offset freeMemory", offsetof(fmi2CallbackFunctions, freeMemory));
    SHOW("offset stepFinished", offsetof(fmi2CallbackFunctions, stepFinished));
    SHOW("offset componentEnvironment", offsetof(fmi2CallbackFunctions, componentEnvironment));
    SHOW("size fmi2Boolean", sizeof(fmi2Boolean));
    SHOW("size fmi2Integer", sizeof(fmi2Integer));
    SHOW("size fmi2Real", sizeof(fmi2Real));
    SHOW("size fmi2ValueReference", sizeof(fmi2ValueReference));
    SHOW("size fmi2Status", sizeof(fmi2Status));
    SHOW("size fmi2Type", sizeof(fmi2Type));
    SHOW("size fmi2StatusKind", sizeof(fmi2StatusKind));
    SHOW("size fmi2Byte", sizeof(fmi2Byte));
    SHOW("fmi2OK", fmi2OK);
    SHOW("fmi2Warning", fmi2Warning);
    SHOW("fmi2Discard", fmi2Discard);
    SHOW("fmi2Error", fmi2Error);
    SHOW("fmi2Fatal", fmi2Fatal);
    SHOW("fmi2CoSimulation", fmi2CoSimulation);
    SHOW("fmi2LastSuccessfulTime", fmi2LastSuccessfulTime);
    SHOW("fmi2Terminated", fmi2Terminated);
    SHOW("fmi2True", fmi2True);
    SHOW("fmi2False", fmi2False);
    return 0;
}
