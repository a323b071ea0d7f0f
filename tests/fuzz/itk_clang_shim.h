#pragma once
// Debian's ITK 5.2 generated itk_compiler_detection.h for GCC alone ("Unsupported compiler"
// under clang). Forced in front of itk_volume_source.cpp in the fuzz build only: its feature
// macros are taken as GCC 12 would set them (clang 14 supports the same C++ features), then
// clang's own macros are back for everything else.
#pragma clang diagnostic push
#pragma clang diagnostic ignored "-Wbuiltin-macro-redefined"
#pragma push_macro("__clang__")
#pragma push_macro("__GNUC__")
#pragma push_macro("__GNUC_MINOR__")
#undef __clang__
#undef __GNUC__
#undef __GNUC_MINOR__
#define __GNUC__ 12
#define __GNUC_MINOR__ 2
#include <itk_compiler_detection.h>
#pragma pop_macro("__GNUC_MINOR__")
#pragma pop_macro("__GNUC__")
#pragma pop_macro("__clang__")
#pragma clang diagnostic pop
