// The few SUNDIALS calls whose spelling differs between 6.x (Debian 12: 6.4) and 7.x, behind
// one interface (private to hamiltonian/ode_solver.cc; not installed):
//   - context creation: SUNContext_Create(void* comm) in 6, SUNContext_Create(SUNComm) in 7;
//   - error reporting: CVodeSetErrHandlerFn per CVODES memory in 6 (removed in 7), a handler
//     stack on the context in 7 (SUNContext_PushErrHandler, after clearing the default one
//     that prints to stderr);
//   - `realtype` is gone in 7; `sunrealtype` exists in both.
#pragma once

#include <cvodes/cvodes.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_types.h>

#include <string>

namespace nauplius::hamiltonian::internal {

#if SUNDIALS_VERSION_MAJOR >= 7
inline int CreateContext(SUNContext* context) { return SUNContext_Create(SUN_COMM_NULL, context); }
#else
inline int CreateContext(SUNContext* context) { return SUNContext_Create(nullptr, context); }
#endif

// Routes every CVODES error message of `cvode_memory` (version 6) or of `context` (version 7)
// to *sink, replacing SUNDIALS' own printing. Returns 0 on success.
#if SUNDIALS_VERSION_MAJOR >= 7
inline void ForwardSundialsError(int /*line*/, const char* function, const char* /*file*/,
                                 const char* message, SUNErrCode /*code*/, void* sink,
                                 SUNContext /*context*/) {
  *static_cast<std::string*>(sink) =
      std::string(function ? function : "") + ": " + (message ? message : "");
}
inline int CaptureErrors(SUNContext context, void* /*cvode_memory*/, std::string* sink) {
  if (SUNContext_ClearErrHandlers(context) != SUN_SUCCESS) return -1;
  return SUNContext_PushErrHandler(context, ForwardSundialsError, sink) == SUN_SUCCESS ? 0 : -1;
}
#else
inline void ForwardCvodesError(int /*code*/, const char* module, const char* function,
                               char* message, void* sink) {
  *static_cast<std::string*>(sink) = std::string(module ? module : "") + "/" +
                                     (function ? function : "") + ": " + (message ? message : "");
}
inline int CaptureErrors(SUNContext /*context*/, void* cvode_memory, std::string* sink) {
  return CVodeSetErrHandlerFn(cvode_memory, ForwardCvodesError, sink);
}
#endif

}  // namespace nauplius::hamiltonian::internal
