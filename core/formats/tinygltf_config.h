// core/formats/tinygltf_config.h: include tinygltf through here, never directly.
//
// The macros that compile out tinygltf's image codecs change what its inline
// code refers to (TinyGLTF's constructor names the stb_image callbacks unless
// TINYGLTF_NO_STB_IMAGE is set), so every translation unit must see the same
// ones: SAAE's glTF files carry no textures, so stb_image, stb_image_write
// and external image files are left out everywhere. core/formats/tinygltf_impl.cpp
// compiles the implementation once.
#pragma once

#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include <tiny_gltf.h>
