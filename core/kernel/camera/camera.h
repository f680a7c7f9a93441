/* Primary rays through pixel centres (docs/camera.md). The host computes the basis once per frame;
 * pixel (x, y), y = 0 the top row, gets d = normalize(forward + sx right + sy up) with
 * sx = (2(x + 0.5)/W - 1) scale_x and sy = (1 - 2(y + 0.5)/H) scale_y. */
#ifndef OCT_KERNEL_CAMERA_CAMERA_H
#define OCT_KERNEL_CAMERA_CAMERA_H

#include "kernel/base/shared_types.h"
#include "kernel/base/vec3.h"

oct_device_inline OctVec3 camera_ray_dir(OctFrame frame, uint32_t x, uint32_t y) {
  float sx = (2.0f * ((float)x + 0.5f) / (float)frame.width - 1.0f) * frame.scale_x;
  float sy = (1.0f - 2.0f * ((float)y + 0.5f) / (float)frame.height) * frame.scale_y;
  OctVec3 d = vec3_add(vec3_from_float4(frame.forward),
                       vec3_add(vec3_scale(vec3_from_float4(frame.right), sx),
                                vec3_scale(vec3_from_float4(frame.up), sy)));
  return vec3_normalize(d);
}

#endif
