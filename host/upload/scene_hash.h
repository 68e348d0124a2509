// scene_hash.h: a stable fingerprint of everything that determines a scene's image (geometry,
// materials, lights, camera, resolution, maxdepth). Stored in the EXR metadata, so that a source
// image can later be checked against the scene it is claimed to come from.
#pragma once

#include "host/upload/scene_setup.h"

#include <cstdint>

namespace mltedit {

uint64_t scene_hash(const HostScene& host);

} // namespace mltedit
