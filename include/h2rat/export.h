// H2RAT_API marks what libh2rat exports. The library is built with hidden visibility, so everything else
// (the network, the safetensors reader, the tokenizer, the oneDNN graph) stays inside it: a controller can
// link only against the public headers in include/h2rat/, and internal symbols cannot clash with its own.
#pragma once

#if defined(_WIN32)
#define H2RAT_API
#elif defined(__GNUC__)
#define H2RAT_API __attribute__((visibility("default")))
#else
#define H2RAT_API
#endif

// H2RAT_LOCAL keeps a nested class of an exported one (the Impl behind a public class) out of the exports.
#if defined(__GNUC__) && !defined(_WIN32)
#define H2RAT_LOCAL __attribute__((visibility("hidden")))
#else
#define H2RAT_LOCAL
#endif
