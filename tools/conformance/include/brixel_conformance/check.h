// check.h - a failed SDK or backend call as an exception, for the tools that drive the SDK (the bake, the
// lab) and the tests.
#ifndef BRIXEL_CONFORMANCE_CHECK_H
#define BRIXEL_CONFORMANCE_CHECK_H

#include "brixel/brixel.h"

namespace bxc {

// Returns when r is BX_OK; else throws std::runtime_error "WHAT failed: RESULT_NAME", followed by
// ": " and the context's last error message when context is given and has one.
void check(bx_result r, const char* what, const bx_context* context = nullptr);

}  // namespace bxc

#endif
