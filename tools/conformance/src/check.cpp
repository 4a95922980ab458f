// check.cpp - a failed call as an exception (check.h).
#include "brixel_conformance/check.h"

#include <stdexcept>
#include <string>

namespace bxc {

void check(bx_result r, const char* what, const bx_context* context) {
    if (r == BX_OK) return;
    std::string msg = std::string(what) + " failed: " + bx_result_name(r);
    if (context && bx_context_last_error(context)[0]) msg += ": " + std::string(bx_context_last_error(context));
    throw std::runtime_error(msg);
}

}  // namespace bxc
