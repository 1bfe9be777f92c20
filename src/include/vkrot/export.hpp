// Symbol visibility of vkrot's public API. A shared libvkrot (BUILD_SHARED_LIBS=ON) is compiled
// with hidden symbols (-fvisibility=hidden): only what the public headers declare between
// VKROT_API_BEGIN and VKROT_API_END is exported. In the static library these change nothing.
#pragma once

#if defined(__GNUC__) || defined(__clang__)
#define VKROT_API_BEGIN _Pragma("GCC visibility push(default)")
#define VKROT_API_END _Pragma("GCC visibility pop")
#else
#define VKROT_API_BEGIN
#define VKROT_API_END
#endif
