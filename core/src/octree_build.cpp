// The canonical octree builder (thesis section 3.3.1): a bounding cube around the scene, split
// into eight while a node holds more than max_prims_per_leaf primitives and lies above max_depth,
// every primitive going to every child it overlaps.
//
// Conservativeness (octree_cells.h) is the invariant everything else rests on: a primitive the
// ray can reach inside a cell must be listed by that cell. Every shortcut below gives the answer
// of the exact tests in octree_cells.cpp, so the tree is theirs.
//
// The build runs one level at a time (build_levels): every node of a level classifies its
// primitives into its children, in chunks that TBB may run on any thread, and the next level's
// primitive lists are scattered from those results in a fixed order. Nodes are therefore produced
// breadth first, which is CanonicalOctree's own order, and nothing about the result depends on the
// scheduling or the thread count.

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <memory_resource>
#include <type_traits>
#include <utility>

#include "fresh_memory.h"
#include "octrace/error.h"
#include "octrace/octree.h"
#include "octree_cells.h"
#include "octree_classify.h"
#include "octree_levels.h"
#include "triangle_slots.h"

// The kernel's own Morton rule (and its depth limit), so that host and device keys cannot drift
// apart.
#include "octrace/host_kernel.h"

namespace octrace {

namespace {

using cells::ChildFrame;
using cells::Classifier;
using cells::DBox;
using cells::enlarged_half;
using cells::PrimRef;
using cells::to_d;

// OctreeBuildMode::Auto builds smaller scenes on the calling thread. On the development VM, in
// runs where the second core was free for part of the time, two threads built the teapot (6,320
// triangles) 1.2 to 1.5 times as fast as one and the 948-triangle bunny 1.2 to 1.3 times; in runs
// where another job had it, they took 0 to 10% longer. A 36-triangle scene took up to twice as long
// (of 15 us), so the threshold keeps scenes of a few dozen primitives serial.
constexpr std::size_t kParallelMinPrims = 512;

// A node's primitives are classified in chunks of at most this many, the unit of parallel work.
// Small enough that the root's list keeps every thread busy, large enough that the per-chunk setup
// (the children's cubes) is noise. A parallel build of a small scene cuts its root's list into
// eight chunks, of at least kMinChunkPrims: else the first levels of a scene of a few thousand
// primitives would run on one thread. The chunks decide only who classifies what, not the result.
constexpr std::uint32_t kChunkPrims = 2048;
constexpr std::uint32_t kMinChunkPrims = 256;

// A level's nodes are decided in blocks of this many, the unit of parallel work there.
constexpr std::uint32_t kBlockNodes = 1024;

// Runs f(i) for i in [0, n), on TBB's threads or on this one.
template <class F>
void for_each_index(bool parallel, std::size_t n, const F& f) {
  if (parallel && n > 1) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t i = r.begin(); i != r.end(); ++i) f(i);
                      });
  } else {
    for (std::size_t i = 0; i < n; ++i) f(i);
  }
}

// Fills `refs` (one per primitive slot: triangle slots[i], or i without slots, then the spheres)
// and returns the bounds of every primitive together. Minimum and maximum are exact, so the order
// in which a parallel reduction combines them does not matter. Vertex indices are checked here,
// once.
template <class Refs>
DBox make_refs(const Scene& scene, std::span<const std::uint32_t> slots, bool parallel,
               Refs& refs) {
  const auto join = [](DBox a, const DBox& b) {
    a.lo = glm::min(a.lo, b.lo);
    a.hi = glm::max(a.hi, b.hi);
    return a;
  };
  const DBox none{glm::dvec3(INFINITY), glm::dvec3(-INFINITY)};
  const auto triangles = [&](std::size_t begin, std::size_t end, DBox b) {
    for (std::size_t i = begin; i < end; ++i) {
      const Triangle& t = scene.triangles[slots.empty() ? i : slots[i]];
      PrimRef& r = refs[i];
      r.id = static_cast<std::uint32_t>(i);
      for (int k = 0; k < 3; ++k) {
        r.v[k] = scene.vertices.at(t.v[k]);
        b.lo = glm::min(b.lo, to_d(r.v[k]));
        b.hi = glm::max(b.hi, to_d(r.v[k]));
      }
    }
    return b;
  };
  const std::size_t n = scene.triangles.size();
  DBox all = parallel ? tbb::parallel_reduce(
                            tbb::blocked_range<std::size_t>(0, n), none,
                            [&](const tbb::blocked_range<std::size_t>& r, DBox b) {
                              return triangles(r.begin(), r.end(), b);
                            },
                            join)
                      : triangles(0, n, none);
  for (std::size_t i = 0; i < scene.spheres.size(); ++i) {
    const Sphere& s = scene.spheres[i];
    const glm::dvec3 c = to_d(s.centre);
    const double r = std::fabs(static_cast<double>(s.radius));
    all = join(all, DBox{c - r, c + r});
    PrimRef& ref = refs[n + i];
    ref.id = static_cast<std::uint32_t>(n + i);
    ref.v[0] = s.centre;
    ref.v[1] = glm::vec3(s.radius, 0.0f, 0.0f);
    ref.v[2] = glm::vec3(0.0f);
  }
  return all;
}

// Moves the primitives and their bounds into the frame of the tree's origin. Every subtraction is
// exact (tree_origin picks an origin for which it is), so the builder classifies the scene's own
// primitives, only written relative to the origin.
// Spheres keep their radius in v[1].x, so only their centre moves.
template <class Refs>
DBox to_origin(const glm::vec3& origin, std::size_t triangles, bool parallel, Refs& refs,
               const DBox& all) {
  for_each_index(parallel, (refs.size() + kChunkPrims - 1) / kChunkPrims, [&](std::size_t b) {
    const std::size_t end = std::min<std::size_t>((b + 1) * kChunkPrims, refs.size());
    for (std::size_t i = b * kChunkPrims; i < end; ++i) {
      PrimRef& r = refs[i];
      r.v[0] -= origin;
      if (i < triangles) {
        r.v[1] -= origin;
        r.v[2] -= origin;
      }
    }
  });
  return DBox{all.lo - to_d(origin), all.hi - to_d(origin)};
}

// A run of one node's primitives, classified as one piece of work.
struct Chunk {
  std::uint32_t node = 0, begin = 0, end = 0;
  std::uint32_t counts[8] = {};  // how many of the run's primitives each child lists
  std::uint32_t out[8] = {};     // where the run's first primitive for each child goes
  unsigned by_id = 0;            // the children (bit o) whose lists are bare ids
};

// A chunk counts its primitives per child in 16-bit fields, four to a word, by adding
// kCountFields[set] for each primitive listed by `set`: no loop over the set's bits, whose exit
// mispredicts.
static_assert(kChunkPrims < 65536);
constexpr std::array<std::array<std::uint64_t, 2>, 256> kCountFields = [] {
  std::array<std::array<std::uint64_t, 2>, 256> t{};
  for (unsigned s = 0; s < 256; ++s)
    for (unsigned o = 0; o < 8; ++o)
      if (s >> o & 1u) t[s][o / 4] |= std::uint64_t{1} << (16 * (o % 4));
  return t;
}();

// A run of a level's nodes, decided as one piece of work: what it adds to the next level's nodes,
// PrimRefs and ids and to the leaf lists, and then where that goes.
struct NodeBlock {
  std::uint32_t begin = 0, end = 0;
  std::size_t first_chunk = 0;  // the first chunk of a node in the block, if any
  std::uint64_t children = 0, refs = 0, ids = 0, leaf_ids = 0;  // counts, then offsets
};

// A split is futile when every child that receives primitives receives all of them and at least
// two do: coincident or overlapping primitives that straddle a plane stay together at every depth,
// and splitting them further would only copy the same list into ever more cells (1000 identical
// triangles would fill every cell along their surface down to max_depth). Such a node stays a
// leaf with more than max_prims_per_leaf primitives. One non-empty child holding everything is
// not futile: a tight cluster descends into a smaller cube until it separates, and the depth cap
// bounds that chain.
bool futile_split(const std::array<std::uint32_t, 8>& child_counts, std::uint32_t count) {
  int non_empty = 0;
  for (std::uint32_t c : child_counts) {
    if (c == 0) continue;
    ++non_empty;
    if (c != count) return false;
  }
  return non_empty >= 2;
}

// Builds the tree below the root, given as the one node of the first level and `refs`, its list.
// Each level is classified in chunks (in parallel or not), decided node by node in order, and
// scattered into the next level's list in chunk order, so every list keeps the ascending order of
// the one above it and the result is the same on any number of threads.
// `pages` backs the large lists, `arena` the levels' nodes.
void build_levels(const Classifier& classifier, const OctreeParams& params, bool parallel,
                  std::pmr::memory_resource* pages, std::pmr::memory_resource* arena,
                  ScratchArray<PrimRef>& refs, Levels& out) {
  const std::size_t guess = 4 * refs.size();  // a level's entries, rarely exceeded
  ScratchArray<PrimRef> next_refs(pages, guess);
  ScratchArray<std::uint32_t> ids(pages, guess), next_ids(pages, guess);  // by_id nodes' lists
  ScratchArray<std::uint8_t> sets(pages, guess);  // per entry of refs: the children that list it
  ScratchArray<Chunk> chunks(pages, refs.size() / 64);
  ScratchArray<NodeBlock> blocks(pages, refs.size() / kBlockNodes + 1);
  const auto leaf_limit = static_cast<std::uint32_t>(params.max_prims_per_leaf);
  const std::uint32_t chunk_prims = parallel ? static_cast<std::uint32_t>(std::clamp<std::size_t>(
                                                   refs.size() / 8, kMinChunkPrims, kChunkPrims))
                                             : kChunkPrims;
  for (int depth = 0;; ++depth) {
    std::pmr::vector<LevelNode>& level = out.nodes.back();
    std::size_t chunk_count = 0;
    for (const LevelNode& n : level)
      if (depth < params.max_depth && n.count > leaf_limit)
        chunk_count += (n.count + chunk_prims - 1) / chunk_prims;
    chunks.reset(chunk_count);
    chunk_count = 0;
    for (std::uint32_t i = 0; depth < params.max_depth && i < level.size(); ++i) {
      const LevelNode& n = level[i];
      if (n.count <= leaf_limit) continue;
      for (std::uint32_t b = n.begin, end = n.begin + n.count; b < end; b += chunk_prims)
        chunks[chunk_count++] = Chunk{i, b, std::min(b + chunk_prims, end)};
    }
    sets.reset(refs.size());
    for_each_index(parallel, chunks.size(), [&](std::size_t c) {
      Chunk& ch = chunks[c];
      const LevelNode& n = level[ch.node];
      const ChildFrame frame(n.centre, n.half);
      classifier.children(frame, &refs[ch.begin], ch.end - ch.begin, &sets[ch.begin]);
      std::uint64_t fields[2] = {0, 0};
      for (std::uint32_t r = ch.begin; r < ch.end; ++r) {
        const unsigned s = sets[r];
        fields[0] += kCountFields[s][0];
        fields[1] += kCountFields[s][1];
      }
      for (int o = 0; o < 8; ++o)
        ch.counts[o] = static_cast<std::uint32_t>(fields[o / 4] >> (16 * (o % 4)) & 0xffffu);
    });
    // What each node becomes. A classified node's children's counts are the sums over its chunks
    // (contiguous, in node order). A leaf's list goes to the output now; an internal node's
    // children go to the next level, with where their lists will be: children that will be split
    // get PrimRefs, the others (most of them, near the depth limit) only ids. Blocks of nodes are
    // decided independently (pass 1), their offsets summed in order, and their output written
    // (pass 2).
    const bool next_is_last = depth + 1 >= params.max_depth;
    const auto child_counts = [&](std::size_t i, std::size_t& c) {
      std::array<std::uint32_t, 8> counts{};
      for (; c < chunks.size() && chunks[c].node == i; ++c)
        for (int o = 0; o < 8; ++o) counts[o] += chunks[c].counts[o];
      return counts;
    };
    const auto child_by_id = [&](std::uint32_t count) {
      return next_is_last || count <= leaf_limit;
    };
    blocks.reset((level.size() + kBlockNodes - 1) / kBlockNodes);
    for_each_index(parallel, blocks.size(), [&](std::size_t b) {
      NodeBlock& blk = blocks[b];
      blk = NodeBlock{};
      blk.begin = static_cast<std::uint32_t>(b * kBlockNodes);
      blk.end =
          static_cast<std::uint32_t>(std::min<std::size_t>(blk.begin + kBlockNodes, level.size()));
      blk.first_chunk = static_cast<std::size_t>(
          std::lower_bound(chunks.data(), chunks.data() + chunks.size(), blk.begin,
                           [](const Chunk& ch, std::uint32_t node) { return ch.node < node; }) -
          chunks.data());
      for (std::size_t i = blk.begin, c = blk.first_chunk; i < blk.end; ++i) {
        LevelNode& n = level[i];
        const bool classified = c < chunks.size() && chunks[c].node == i;
        const std::array<std::uint32_t, 8> counts = child_counts(i, c);
        if (n.count == 0) continue;
        if (classified && !futile_split(counts, n.count)) {
          n.kind = OCT_NODE_INTERNAL;
          blk.children += 8;
          for (std::uint32_t k : counts) (child_by_id(k) ? blk.ids : blk.refs) += k;
        } else {
          n.kind = OCT_NODE_LEAF;
          blk.leaf_ids += n.count;
        }
      }
    });
    std::uint64_t children = 0, ref_total = 0, id_total = 0, leaf_ids = 0;
    for (std::size_t b = 0; b < blocks.size(); ++b) {
      NodeBlock& blk = blocks[b];
      blk.children = std::exchange(children, children + blk.children);
      blk.refs = std::exchange(ref_total, ref_total + blk.refs);
      blk.ids = std::exchange(id_total, id_total + blk.ids);
      blk.leaf_ids = std::exchange(leaf_ids, leaf_ids + blk.leaf_ids);
    }
    if (std::max(ref_total, id_total) > UINT32_MAX)
      throw Error(fmt::format("octree build: level {} would list {} primitives, more than 2^32",
                              depth + 1, ref_total + id_total));
    std::pmr::vector<LevelNode> next(children, arena);
    std::uint32_t* const leaf_out = out.leaf_prims.extend(leaf_ids);
    for_each_index(parallel, blocks.size(), [&](std::size_t b) {
      const NodeBlock& blk = blocks[b];
      std::uint64_t child = blk.children, ref_at = blk.refs, id_at = blk.ids,
                    leaf_at = blk.leaf_ids;
      for (std::size_t i = blk.begin, c = blk.first_chunk; i < blk.end; ++i) {
        LevelNode& n = level[i];
        const std::array<std::uint32_t, 8> counts = child_counts(i, c);
        if (n.kind == OCT_NODE_INTERNAL) {
          n.first_child = static_cast<std::uint32_t>(child);
          for (int o = 0; o < 8; ++o) {
            LevelNode& ch = next[child++];
            ch.centre = cells::child_centre(n.centre, n.half, o);
            ch.half = n.half * 0.5f;
            ch.key = morton_child_key(n.key, static_cast<std::uint32_t>(o));
            ch.count = counts[static_cast<std::size_t>(o)];
            ch.kind = ch.count == 0 ? OCT_NODE_EMPTY_LEAF : OCT_NODE_LEAF;
            ch.by_id = child_by_id(ch.count);
            std::uint64_t& at = ch.by_id ? id_at : ref_at;
            ch.begin = static_cast<std::uint32_t>(at);
            at += ch.count;
          }
        } else if (n.kind == OCT_NODE_LEAF) {
          std::uint32_t* to = leaf_out + leaf_at;
          if (n.by_id) {
            std::memcpy(to, &ids[n.begin], n.count * sizeof(std::uint32_t));
          } else {
            for (std::uint32_t r = 0; r < n.count; ++r) to[r] = refs[n.begin + r].id;
          }
          // From here on a leaf's begin is its list's place in the output.
          n.begin = static_cast<std::uint32_t>(to - out.leaf_prims.data());
          leaf_at += n.count;
        }
      }
    });
    if (children == 0) return;

    // Each chunk's place in the next level: its node's children's ranges, after the chunks of the
    // same node before it.
    std::uint32_t cursor[8] = {};
    for (std::size_t c = 0; c < chunks.size(); ++c) {
      Chunk& ch = chunks[c];
      const LevelNode& n = level[ch.node];
      if (n.kind != OCT_NODE_INTERNAL) continue;
      if (c == 0 || chunks[c - 1].node != ch.node)
        for (int o = 0; o < 8; ++o) cursor[o] = next[n.first_child + o].begin;
      ch.by_id = 0;
      for (int o = 0; o < 8; ++o) {
        ch.out[o] = cursor[o];
        cursor[o] += ch.counts[o];
        ch.by_id |= unsigned{next[n.first_child + o].by_id} << o;
      }
    }
    next_refs.reset(ref_total);
    next_ids.reset(id_total);
    for_each_index(parallel, chunks.size(), [&](std::size_t c) {
      Chunk& ch = chunks[c];
      if (level[ch.node].kind != OCT_NODE_INTERNAL) return;
      for (std::uint32_t r = ch.begin; r < ch.end; ++r) {
        const unsigned s = sets[r];
        for (unsigned rest = s & ~ch.by_id; rest != 0; rest &= rest - 1)
          next_refs[ch.out[std::countr_zero(rest)]++] = refs[r];
        for (unsigned rest = s & ch.by_id; rest != 0; rest &= rest - 1)
          next_ids[ch.out[std::countr_zero(rest)]++] = refs[r].id;
      }
    });
    out.nodes.push_back(std::move(next));
    refs.swap(next_refs);
    ids.swap(next_ids);
  }
}

// Writes the levels into `tree` breadth first: each level's nodes in order, after all of the
// levels above, and the leaf lists as build_levels concatenated them.
void emit(const Levels& levels, bool parallel, CanonicalOctree& tree) {
  std::vector<std::size_t> level_base(levels.nodes.size() + 1, 0);
  for (std::size_t d = 0; d < levels.nodes.size(); ++d)
    level_base[d + 1] = level_base[d] + levels.nodes[d].size();
  const std::size_t total = level_base.back();
  tree.nodes.clear();
  tree.nodes.reserve(total);
  prepare_for_writing(tree.nodes.data(), total * sizeof(OctreeNode));
  tree.nodes.resize(total);
  tree.leaf_prims.clear();
  tree.leaf_prims.reserve(levels.leaf_prims.size());
  prepare_for_writing(tree.leaf_prims.data(), levels.leaf_prims.size() * sizeof(std::uint32_t));
  tree.leaf_prims.assign(levels.leaf_prims.data(),
                         levels.leaf_prims.data() + levels.leaf_prims.size());
  for (std::size_t d = 0; d < levels.nodes.size(); ++d) {
    const auto& l = levels.nodes[d];
    for (const LevelNode& n : l) {
      tree.internal += n.kind == OCT_NODE_INTERNAL;
      tree.leaves += n.kind == OCT_NODE_LEAF;
      tree.empty_leaves += n.kind == OCT_NODE_EMPTY_LEAF;
      if (n.kind == OCT_NODE_LEAF) tree.max_leaf_prims = std::max(tree.max_leaf_prims, n.count);
    }
    for_each_index(parallel, (l.size() + kBlockNodes - 1) / kBlockNodes, [&](std::size_t b) {
      const std::size_t end = std::min<std::size_t>((b + 1) * kBlockNodes, l.size());
      for (std::size_t i = b * kBlockNodes; i < end; ++i) {
        const LevelNode& n = l[i];
        OctreeNode& out = tree.nodes[level_base[d] + i];
        out.centre = n.centre;
        out.half = n.half;
        out.kind = n.kind;
        out.level = static_cast<std::int32_t>(d);
        out.key = n.key;
        if (n.kind == OCT_NODE_INTERNAL) {
          for (int o = 0; o < 8; ++o)
            out.children[o] = static_cast<std::int32_t>(level_base[d + 1] + n.first_child + o);
        } else if (n.kind == OCT_NODE_LEAF) {
          out.first_prim = n.begin;
          out.prim_count = n.count;
        }
      }
    });
  }
  tree.depth = static_cast<int>(levels.nodes.size()) - 1;
}

}  // namespace

void validate_octree_params(const OctreeParams& p) {
  if (p.max_depth < 0 || p.max_depth > OCT_MORTON_MAX_DEPTH)
    throw OptionError("--max-depth",
                      fmt::format("{} is outside 0..{} (the 32-bit Morton key holds {} levels)",
                                  p.max_depth, OCT_MORTON_MAX_DEPTH, OCT_MORTON_MAX_DEPTH));
  if (p.max_prims_per_leaf < 1)
    throw OptionError("--max-prims-per-leaf", fmt::format("{} is below 1", p.max_prims_per_leaf));
}

void build_octree_levels(const Scene& scene, const OctreeParams& params,
                         const OctreeBuildOptions& options,
                         const std::function<void(const Levels&, const LevelsFrame&)>& write) {
  if (scene.prim_count() > UINT32_MAX)
    throw Error("octree build: more than 2^32 primitives (ids are 32-bit)");
  const int threads = tbb::this_task_arena::max_concurrency();
  LevelsFrame frame;
  frame.parallel = options.mode == OctreeBuildMode::Parallel ||
                   (options.mode == OctreeBuildMode::Auto &&
                    scene.prim_count() >= kParallelMinPrims && threads > 1);
  frame.threads = frame.parallel ? threads : 1;
  // The large lists come from `pages` directly; the levels' nodes, which live until the end, from
  // an arena over it. The arena's first block grows with the scene up to 1 MiB: a fixed 1 MiB block
  // is a huge-page mapping whose first touch zeroes 2 MiB, which for a scene of a few hundred
  // primitives was most of its build (the Cornell box: 0.4 ms to 0.01 ms).
  HugePageResource pages;
  std::pmr::monotonic_buffer_resource arena(
      std::clamp<std::size_t>(64 * scene.prim_count(), 4096, std::size_t{1} << 20), &pages);
  ScratchArray<PrimRef> refs(&pages, scene.prim_count());
  refs.reset(scene.prim_count());
  check_triangle_slots(scene, options.triangle_slots);
  DBox all = make_refs(scene, options.triangle_slots, frame.parallel, refs);
  frame.origin = cells::tree_origin(all);
  if (frame.origin != glm::vec3(0.0f))
    all = to_origin(frame.origin, scene.triangles.size(), frame.parallel, refs, all);
  cells::root_cube(all, frame.origin, params.max_depth, frame.centre, frame.half);
  Levels levels(&pages, scene.prim_count());
  LevelNode root;
  root.centre = frame.centre;
  root.half = frame.half;
  root.count = static_cast<std::uint32_t>(scene.prim_count());
  levels.nodes.emplace_back(1, root, &arena);
  build_levels(Classifier(scene.triangles.size(),
                          options.isa == OctreeBuildIsa::Auto && cells::cpu_has_avx2()),
               params, frame.parallel, &pages, &arena, refs, levels);
  write(levels, frame);
}

CanonicalOctree build_octree(const Scene& scene, const OctreeParams& params,
                             const OctreeBuildOptions& options) {
  validate_octree_params(params);
  CanonicalOctree tree;
  tree.params = params;
  if (scene.prim_count() == 0) {
    // Nothing to hold: a single empty root around the origin keeps every layout well formed.
    tree.half = 1.0f;
    OctreeNode root;
    root.half = tree.half;
    tree.nodes.push_back(root);
    tree.empty_leaves = 1;
    return tree;
  }
  build_octree_levels(scene, params, options, [&](const Levels& levels, const LevelsFrame& f) {
    tree.origin = f.origin;
    tree.centre = f.centre;
    tree.half = f.half;
    emit(levels, f.parallel, tree);
    tree.build_threads = f.threads;
  });
  return tree;
}

}  // namespace octrace
