// bsdf_thin.h: a thin dielectric slab (pbrt-v4 "thindielectric": ThinDielectricBxDF), smooth
// only, two-sided.
//
// Light inside a thin slab bounces between its two parallel interfaces; every exit leaves either
// in the mirror direction (back out of the entry side) or straight on (the two refractions undo
// each other, wi = -wo, with no net radiance scaling). With R = FrDielectric(|cos theta_o|, eta)
// and T = 1 - R at each interface, the series over the bounces gives
//   R' = R + T^2 R (1 + R^2 + R^4 + ...) = R + T^2 R / (1 - R^2) = 2 R / (1 + R),
//   T' = T^2 (1 + R^2 + ...) = T^2 / (1 - R^2) = (1 - R) / (1 + R) = 1 - R'
// (pbrt-v4, "Thin Dielectric BSDF"). Two delta lobes: reflection (MLT_LOBE_REFLECT) with weight
// and probability R', pass-through (MLT_LOBE_PASS, as an interface) with weight and probability
// T'. At total internal reflection (eta < 1) R = 1 and everything reflects.
#ifndef MLTEDIT_BSDF_THIN_H
#define MLTEDIT_BSDF_THIN_H

#include "fresnel.h"
#include "types.h"

// R' for wo.
MLT_FN float thin_dielectric_reflectance(const Material* m, float3 wo) {
    float R = fr_dielectric(fabs(wo.z), m->eta);
    return R < 1.0f ? 2.0f * R / (1.0f + R) : 1.0f;
}

#endif // MLTEDIT_BSDF_THIN_H
