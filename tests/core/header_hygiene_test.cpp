// What a file that uses the engine sees: the World, scenes and the scene files pull in no
// xsimd (and so none of the x86 intrinsics it brings; Eigen, part of the API, brings its own
// where -march allows): the SIMD headers stay in the kernels' own files (core/simd/). Checked
// when this file compiles: it includes nothing else first.
#include "core/scenes/scene_file.hpp"
#include "core/world.hpp"

#if defined(XSIMD_HPP)
#error "core/world.hpp or core/scenes/scene_file.hpp includes xsimd: keep it in core/simd/ and the kernels"
#endif
