// bsdf_lobes.h: the identities of the delta lobes and the directions they stand for, shared by
// every bsdf_*.h header and by bsdf.h.
//
// A delta lobe only ever matches by identity, never by comparing directions with a tolerance
// (bsdf.h). Its direction is built from components, (-x, -y, z) for reflection about the shading
// normal in the local frame instead of 2 (w . n) n - w, which keeps it bit-exact, so S and T
// agree on it.
#ifndef MLTEDIT_BSDF_LOBES_H
#define MLTEDIT_BSDF_LOBES_H

#include "kernels/shared/core/compat.h"

// MLT_LOBE_NONE:    direction not from a delta lobe (non-delta lobe, or light sampling)
// MLT_LOBE_REFLECT: specular reflection about the shading normal: wi = (-wo.x, -wo.y, wo.z)
// MLT_LOBE_REFRACT: specular refraction; its identity includes the material's eta
// MLT_LOBE_PASS:    pass-through: wi = -wo (interface, thin dielectric)
#define MLT_LOBE_NONE 0u
#define MLT_LOBE_REFLECT 1u
#define MLT_LOBE_REFRACT 2u
#define MLT_LOBE_PASS 3u

MLT_FN float3 specular_reflect_dir(float3 wo) {
    return make_float3(-wo.x, -wo.y, wo.z);
}

MLT_FN float3 pass_through_dir(float3 wo) {
    return -wo;
}

#endif // MLTEDIT_BSDF_LOBES_H
