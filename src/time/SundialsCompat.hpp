#pragma once
// The one place that knows which SUNDIALS major version is installed (6.x on Debian, 7.x
// upstream). Everything else in lpm_arkode uses only the 6.4 API that 7.x still provides.
// Covered:
//  - SUNContext_Create takes a SUNComm in 7.x (SUN_COMM_NULL), a void* in 6.x (nullptr).
//  - Error messages: 6.x installs a handler per integrator (ERKStepSetErrHandlerFn /
//    ARKStepSetErrHandlerFn), 7.x removed those in favour of the context's handler stack.
//  - sunrealtype must be double: states are handed over as std::span<double>.
// The stepper-specific ERKStep*/ARKStep* setters used by Arkode.cpp are deprecated (not removed)
// from 7.1 on; src/time/CMakeLists.txt silences -Wdeprecated-declarations for 7.x only.
#include <arkode/arkode_arkstep.h>
#include <arkode/arkode_erkstep.h>
#include <sundials/sundials_config.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_types.h>

#include <string>
#include <type_traits>

namespace lpm::sundials_compat {

static_assert(std::is_same_v<sunrealtype, double>, "lpm needs SUNDIALS built with double precision");

inline int create_context(SUNContext* ctx) {
#if SUNDIALS_VERSION_MAJOR >= 7
  return SUNContext_Create(SUN_COMM_NULL, ctx);
#else
  return SUNContext_Create(nullptr, ctx);
#endif
}

namespace detail {
#if SUNDIALS_VERSION_MAJOR >= 7
inline void forward(int, const char*, const char*, const char* msg, SUNErrCode, void* slot, SUNContext) {
  static_cast<std::string*>(slot)->assign(msg);
}
#else
inline void forward(int, const char*, const char*, char* msg, void* slot) {
  static_cast<std::string*>(slot)->assign(msg);
}
#endif
}  // namespace detail

// Stores the latest error message in *last_message instead of printing it to stderr;
// last_message must outlive the integrator and the context. `explicit_rk` tells ERKStep (true)
// from ARKStep (false) memory, which 6.x needs.
inline int capture_errors(SUNContext ctx, void* arkode_mem, bool explicit_rk, std::string* last_message) {
#if SUNDIALS_VERSION_MAJOR >= 7
  (void)arkode_mem;
  (void)explicit_rk;
  if (const int flag = SUNContext_ClearErrHandlers(ctx); flag != 0) return flag;
  return SUNContext_PushErrHandler(ctx, detail::forward, last_message);
#else
  (void)ctx;
  return explicit_rk ? ERKStepSetErrHandlerFn(arkode_mem, detail::forward, last_message)
                     : ARKStepSetErrHandlerFn(arkode_mem, detail::forward, last_message);
#endif
}

}  // namespace lpm::sundials_compat
