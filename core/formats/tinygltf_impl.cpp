// core/formats/tinygltf_impl.cpp: the one translation unit that compiles tinygltf.
//
// Debian ships tinygltf as a header whose implementation is switched on by
// TINYGLTF_IMPLEMENTATION in exactly one .cpp; the image codecs are compiled
// out by core/formats/tinygltf_config.h. A file with images still loads, its images
// are simply not decoded.
#define TINYGLTF_IMPLEMENTATION
#include "core/formats/tinygltf_config.h"
