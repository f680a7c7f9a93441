/* Feature bits a scene may call for (DESIGN.md section 6). Scene::features() derives the mask from
 * content. Shared code asks through OCT_HAS_FEATURE only: in a specialised variant (compiled with
 * OCT_FEATURES_FIXED defined) it is a compile-time constant; in the generic variant it is a uniform
 * run-time test of the scene's mask. */
#ifndef OCT_KERNEL_FEATURES_H
#define OCT_KERNEL_FEATURES_H

#define OCT_FEATURE_TRIANGLES (1u << 0)
#define OCT_FEATURE_SPHERES (1u << 1)
#define OCT_FEATURE_SHADOWS (1u << 2)
#define OCT_FEATURE_REFLECTION (1u << 3)
#define OCT_FEATURE_REFRACTION (1u << 4)
#define OCT_FEATURE_SPECULAR (1u << 5)
#define OCT_FEATURE_ALL 0x3fu

#ifdef OCT_FEATURES_FIXED
#define OCT_HAS_FEATURE(info, bit) (((OCT_FEATURES_FIXED) & (bit)) != 0u)
#else
#define OCT_HAS_FEATURE(info, bit) ((((info)->features) & (bit)) != 0u)
#endif

#endif
