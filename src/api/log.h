// The library's one way to speak outside a Status: h2rat::set_log_callback's callback (stderr by default).
#pragma once

#include "h2rat/h2rat.h"

namespace h2rat {

// printf-style; formatted into a fixed buffer (long messages are cut), so it allocates nothing.
void log_message(LogLevel level, const char* fmt, ...) noexcept
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

}  // namespace h2rat
