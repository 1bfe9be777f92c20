// Symbol visibility of vkrot's public API. In a shared libvkrot (BUILD_SHARED_LIBS=ON) vkrot's
// internal libraries are compiled with hidden symbols (-fvisibility=hidden); what the public
// headers declare between VKROT_API_BEGIN and VKROT_API_END keeps default visibility wherever
// it is compiled (the error type thrown from the internals, for one), and src/engine/exports.map
// keeps the internal namespaces out of the exports. In the static library these change nothing.
#pragma once

#if defined(__GNUC__) || defined(__clang__)
#define VKROT_API_BEGIN _Pragma("GCC visibility push(default)")
#define VKROT_API_END _Pragma("GCC visibility pop")
#else
#define VKROT_API_BEGIN
#define VKROT_API_END
#endif
