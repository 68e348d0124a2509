// pfm_io.h: reading Portable Float Map images (.pfm), which pbrt-v4 reads wherever it reads
// images, and which 13 folders of the public pbrt-v4 scene collection use for environment maps.
//
// The format: "PF" (RGB) or "Pf" (grey), whitespace, width and height, whitespace, a scale whose
// sign gives the byte order (negative: little-endian), one whitespace character, then
// width * height * channels 32-bit floats, rows from the bottom up. As pbrt-v4 does, the values
// are multiplied by |scale| when it is not 1.
#pragma once

#include "meshio/image_io.h"

#include <string>

namespace mltedit {

// One layer "" of R, G, B (a grey map replicated), rows from the top as every Image. Throws
// ImageError naming the file and what was expected: a bad magic number, size or scale, or fewer
// pixel bytes than the header promises.
Image read_pfm(const std::string& path);

} // namespace mltedit
