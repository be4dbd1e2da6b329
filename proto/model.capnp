@0xf80de522e92ac889;
# The K10 model file: one Cap'n Proto message holding every level of detail of an object.
# Levels are stored once (paper §3-4): each ball carries the level at which it is removed and the
# survivor it maps to; each level adds only how its edges differ from the contraction of the
# previous level's (removed balls replaced by their parents) and the primitives relaxation changed.

$import "/capnp/c++.capnp".namespace("k10::proto");

const modelFormatVersion :UInt32 = 5;
# Version 1 (still read) stored every level's full edge list in edgeA/edgeB.
# Version 3 adds upAxis (versions 1 and 2 read as z up).
# Version 4 adds the optional referenceDistance (older files: none; --colour-by level-error
# refuses them).
# Version 5 adds Level.kernel and Level.strengths, a level's own blend kernel and ball strengths
# (older files: every level uses Model.kernel and the inherited strengths).

struct Grid {
  dims    @0 :List(UInt32);    # x, y, z voxel counts
  spacing @1 :List(Float64);   # physical size of a voxel along x, y, z
  origin  @2 :List(Float64);   # physical centre of voxel (0,0,0)
}

struct BlendKernel {
  # f_i(p) = s_i (1 - d^2/R_i^2)^2 for d < R_i with R_i = radiusFactor * r_i; surface f = threshold.
  radiusFactor @0 :Float64 = 1.3;
  threshold    @1 :Float64 = 0.5;
  fitted       @2 :Bool;       # true when the preprocess fitted (k, eps) to the object
}

struct Balls {
  # Structure of arrays, physical units; index i is ball i everywhere in the model.
  x        @0 :List(Float32);
  y        @1 :List(Float32);
  z        @2 :List(Float32);
  radius   @3 :List(Float32);
  strength @4 :List(Float32);  # s_i of the blob kernel (1 unless relaxation changed it)
  removedAtLevel @5 :List(UInt16);  # ball i belongs to levels 0 .. removedAtLevel-1
  parent   @6 :List(UInt32);   # survivor that a removed ball maps to (itself while alive)
}

struct ChangedBall {
  index    @0 :UInt32;
  x        @1 :Float32;
  y        @2 :Float32;
  z        @3 :Float32;
  radius   @4 :Float32;
  strength @5 :Float32;
}

struct LevelStats {
  primitives     @0 :UInt32;
  coverage       @1 :Float64;
  iou            @2 :Float64;
  hausdorffVox   @3 :Float64;
  hausdorffRel   @4 :Float64;
  b0             @5 :Int32;
  b1             @6 :Int32;
  iouBeforeRelax @7 :Float64;
  measured       @8 :Bool;     # false while no error figures were computed for this level
  # Surface figures (DESIGN.md ndev_mean, ndev_p95, area_ratio); absent in older files.
  ndevMean        @9 :Float64;
  ndevP95         @10 :Float64;
  areaRatio       @11 :Float64;
  surfaceMeasured @12 :Bool;
}

struct Level {
  stats   @0 :LevelStats;
  # Overlap-graph edges as index pairs. Level 0: all of them. Levels >= 1: the edges this level
  # has beyond the contraction of the previous level's edges (pairs (min, max), sorted).
  edgeA   @1 :List(UInt32);
  edgeB   @2 :List(UInt32);
  changed @3 :List(ChangedBall);  # primitives whose relaxed values differ from the base arrays
  droppedA @4 :List(UInt32);   # levels >= 1: edges of that contraction this level does not have
  droppedB @5 :List(UInt32);
  kernel   @6 :BlendKernel;    # this level's own (k, eps) when set; absent: Model.kernel
  strengths @7 :List(Float32); # this level's own ball strengths, one per ball of the level in
                               # index order, replacing the inherited ones (not inherited by
                               # coarser levels); absent: the inherited strengths
}

struct Topology {
  b0 @0 :Int32;
  b1 @1 :Int32;
  b2 @2 :Int32;
}

struct ReferenceDistance {
  # The input object's signed distance (positive inside; k10/model/reference_distance.hpp) on a
  # coarse grid aligned with the voxel grid, quantised to int8 codes of `step` physical units.
  dims     @0 :List(UInt32);   # samples along x, y, z
  origin   @1 :List(Float64);  # physical centre of sample (0,0,0)
  spacing  @2 :List(Float64);  # physical distance between samples along x, y, z
  step     @3 :Float64;        # physical distance of one code (codes saturate at +-127)
  rawBytes @4 :UInt64;         # dims[0] * dims[1] * dims[2]
  codes    @5 :Data;           # zlib (deflate) stream of the int8 codes, x fastest, each as its
                               # difference to the previous code of its row (mod 256; the row's
                               # first as itself)
}

struct Model {
  formatVersion @0 :UInt32;
  source        @1 :Text;       # input path or synth: name
  grid          @2 :Grid;
  kernel        @3 :BlendKernel;
  balls         @4 :Balls;
  levels        @5 :List(Level);
  topology      @6 :Topology;   # of the input object
  voxelsInside  @7 :UInt64;
  contentHash   @8 :Text;       # hex BLAKE2b-256 of everything above (common/model model_hash);
                                # files written before it: 16-digit XXH3-64
  createdBy     @9 :Text;
  upAxis        @10 :UInt8;     # the input's up: 0 z, 1 y, 2 x, 3 -z, 4 -y, 5 -x (k10/up_axis.hpp)
  referenceDistance @11 :ReferenceDistance;  # absent: none (hashed with the levels when present)
}
