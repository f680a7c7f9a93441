/* Feature bits a scene may call for (DESIGN.md section 6). Scene::features() derives the mask from
 * content; shared code asks through OCT_HAS_FEATURE (base/variant.h). */
#ifndef OCT_KERNEL_BASE_FEATURE_BITS_H
#define OCT_KERNEL_BASE_FEATURE_BITS_H

#define OCT_FEATURE_TRIANGLES (1u << 0)
#define OCT_FEATURE_SPHERES (1u << 1)
#define OCT_FEATURE_SHADOWS (1u << 2)
#define OCT_FEATURE_REFLECTION (1u << 3)
#define OCT_FEATURE_REFRACTION (1u << 4)
#define OCT_FEATURE_SPECULAR (1u << 5)
#define OCT_FEATURE_ALL 0x3fu

#endif
