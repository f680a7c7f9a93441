/* Hash layout, host-visible part (thesis section 3.3.2.1): node keys are Morton codes, root key 1,
 * child key (parent << 3) | octant; a key lives in slot key mod m, and each slot is a fixed-size
 * bucket of `bucket` entries scanned until the key matches (open chaining in a sequential list).
 * Accessors in octree/hash/access.h.
 *
 *   key bits: [1][3 bits level 1 octant][3 bits level 2 octant]...  32-bit keys allow depth 10.
 *   hash_nodes: m slots * bucket entries, entry (slot, j) at slot * bucket + j; a bucket fills
 *   from the front, so the first INVALID entry ends it. */
#ifndef OCT_KERNEL_OCTREE_HASH_FORMAT_H
#define OCT_KERNEL_OCTREE_HASH_FORMAT_H

#define OCT_MORTON_MAX_DEPTH 10

/* One bucket entry: the thesis's HashItem (section 3.3.3).
 *   bytes  0..15 box        centre x, y, z and half-size (w) of the node's cube
 *   bytes 16..19 key        Morton key; 0 in an INVALID entry
 *   bytes 20..23 leaf       column of the leaf primitive matrix, -1 unless kind is LEAF
 *   bytes 24..27 kind       OCT_NODE_*
 *   bytes 28..31 level      depth below the root (root 0)
 * 32 bytes. */
typedef struct OctHashNode {
  float4 box;
  uint32_t key;
  int32_t leaf;
  int32_t kind;
  int32_t level;
} OctHashNode;
OCT_STATIC_ASSERT(sizeof(OctHashNode) == 32, oct_hash_node_size);

/* bytes 0..3 slots (m), 4..7 bucket (entries per slot), 8..15 padding. 16 bytes. */
typedef struct OctHashParams {
  uint32_t slots;
  uint32_t bucket;
  uint32_t pad0;
  uint32_t pad1;
} OctHashParams;
OCT_STATIC_ASSERT(sizeof(OctHashParams) == 16, oct_hash_params_size);

#define OCT_HASH_BUFFERS(X) X(OctHashNode, hash_nodes)

#endif
