/* exemplary_t.h once per instruction-set level for the dtype the includer defines (T, SPLIT,
 * SQRT and DT, the dtype's suffix): the loops F(name) = name DT for the compiler's default and,
 * where HAVE_LEVELS, name DT _v3 and name DT _v4 for x86-64-v3 (AVX2) and x86-64-v4 (AVX-512). */
#define PASTE_(a, b, c) a##b##c
#define PASTE(a, b, c) PASTE_(a, b, c)

#define TARGET
#define F(name) PASTE(name, DT, )
#include "exemplary_t.h"
#undef F
#undef TARGET
#ifdef HAVE_LEVELS
#define TARGET __attribute__((target("arch=x86-64-v3")))
#define F(name) PASTE(name, DT, _v3)
#include "exemplary_t.h"
#undef F
#undef TARGET
#define TARGET __attribute__((target("arch=x86-64-v4")))
#define F(name) PASTE(name, DT, _v4)
#include "exemplary_t.h"
#undef F
#undef TARGET
#endif

#undef PASTE
#undef PASTE_
