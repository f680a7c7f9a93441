/* Identifiers shared by host and device: node kinds (thesis section 3.3.3), layouts and
 * traversals. Each backend reports the layouts and traversals it supports as bit masks
 * (1u << OCT_LAYOUT_x, 1u << OCT_TRAVERSAL_x). */
#ifndef OCT_KERNEL_BASE_IDS_H
#define OCT_KERNEL_BASE_IDS_H

#define OCT_NODE_LEAF 0
#define OCT_NODE_EMPTY_LEAF 1
#define OCT_NODE_INTERNAL 2
#define OCT_NODE_INVALID 3

#define OCT_LAYOUT_EXHAUSTIVE 0
#define OCT_LAYOUT_LINEAR 1
#define OCT_LAYOUT_HASH 2
#define OCT_LAYOUT_SPARSE 3
#define OCT_LAYOUT_COUNT 4

#define OCT_TRAVERSAL_BFS 0
#define OCT_TRAVERSAL_ORDERED 1
#define OCT_TRAVERSAL_COUNT 2

#endif
