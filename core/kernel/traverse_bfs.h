/* The thesis's traversal (Annex A): breadth first with a fixed-size queue, testing the primitives
 * of every leaf the ray crosses, with no early exit. The queue is a ring so that its size bounds the
 * frontier, not the whole walk; a ray whose frontier would overflow it is flagged
 * (OCT_PIXEL_QUEUE_OVERFLOW) rather than silently truncated, and the host refuses depths whose
 * worst-case frontier exceeds it (bfs_queue_fits in core/src/octree_layout.cpp). */
#ifndef OCT_KERNEL_TRAVERSE_BFS_H
#define OCT_KERNEL_TRAVERSE_BFS_H

#define OCT_BFS_QUEUE_SIZE 1024

oct_device_inline void traverse_bfs(oct_private const OctKernelGlobals *kg,
                                    oct_private const OctRayState *ray,
                                    oct_private OctHitState *hit) {
  int queue[OCT_BFS_QUEUE_SIZE];
  uint32_t head = 0u, count = 0u;
  OctNode node;
  int root = layout_root(kg, &node);
  if (root < 0) return;
  float te, tx;
  hit->nodes_visited += 1u;
  if (!box_intersect(node.box, ray, &te, &tx)) return;
  if (node.kind == OCT_NODE_LEAF) {
    leaf_test_prims(kg, ray, node.prim_list, hit);
    return;
  }
  if (node.kind != OCT_NODE_INTERNAL) return;
  int current = root;
  for (;;) {
    for (uint32_t octant = 0u; octant < 8u; ++octant) {
      OctNode c;
      int child = layout_child(kg, current, node, octant, &c);
      if (child < 0) continue;
      if (c.kind == OCT_NODE_INVALID || c.kind == OCT_NODE_EMPTY_LEAF) continue;
      hit->nodes_visited += 1u;
      if (!box_intersect(c.box, ray, &te, &tx)) continue;
      if (c.kind == OCT_NODE_LEAF) {
        leaf_test_prims(kg, ray, c.prim_list, hit);
      } else if (count < (uint32_t)OCT_BFS_QUEUE_SIZE) {
        queue[(head + count) % (uint32_t)OCT_BFS_QUEUE_SIZE] = child;
        count += 1u;
      } else {
        hit->flags |= OCT_PIXEL_QUEUE_OVERFLOW;
      }
    }
    if (count == 0u) break;
    current = queue[head];
    head = (head + 1u) % (uint32_t)OCT_BFS_QUEUE_SIZE;
    count -= 1u;
    node = layout_node(kg, current);
  }
}

#endif
