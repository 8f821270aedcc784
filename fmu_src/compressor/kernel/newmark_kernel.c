/* newmark_kernel.c: the compiled Newmark kernel, built as one translation unit from its parts (so
 * that the compiler sees, and inlines across, all of it); what each part holds: kernel.h.
 * native.build_kernel compiles this file with contract.h, generated from kernel_contract.py, in
 * the include path. */
#include "kernel.h"
#include "film_integrals.c"
#include "film_short.c"
#include "film_long.c"
#include "film_finite.c"
#include "contact.c"
#include "films.c"
#include "loads.c"
#include "refrigerants.c"
#include "ideal_gas.c"
#include "valves.c"
#include "cylinder.c"
#include "mechanism.c"
#include "system.c"
#include "integrator.c"
#include "api.c"
