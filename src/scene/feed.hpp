// SPDX-License-Identifier: Apache-2.0
// Factories (particle sources at a target mass rate) and sinks (named boxes that collect), as
// Model entities; their running state lives in State so that a checkpoint carries it.
#pragma once

#include <algorithm>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "core/vec3.hpp"

namespace pdem {

// One discrete size class of a feed.
struct SizeClass {
  double diameter = 0.0;       // m, every particle of the class has it
  double lower = 0.0;          // m, class bounds (for reports)
  double upper = 0.0;          // m
  double mass_fraction = 0.0;  // of the feed mass, summing to 1 over the classes
};

// Discretise a cumulative-passing curve cut to [min, max] into n classes of equal width in log d;
// each class's diameter is the geometric mean of its bounds and its mass fraction the curve's mass
// between them (renormalised to the cut).
class SizeDistribution;
std::vector<SizeClass> discretise(const SizeDistribution& curve, int n, double scale = 1.0);

struct Factory {
  std::string name;
  std::uint16_t material = 0;
  Vec3 box_min, box_max;           // insertion region (particle centres and extents inside)
  double mass_rate = 0.0;          // kg/s
  double start = 0.0, stop = 0.0;  // s
  double interval = 0.01;          // s between insertion batches
  Vec3 velocity;                   // m/s, initial velocity of inserted particles
  std::vector<SizeClass> classes;
  std::int32_t class_offset = 0;  // global class index of classes[0] (classes.csv numbering)
  std::uint64_t seed = 0;
  int max_attempts = 60;  // random placement tries per particle and batch
};

// A named sink: one or more boxes; a particle whose centre enters any of them is collected.
struct SinkBox {
  Vec3 min, max;
};
struct Sink {
  std::string name;
  std::vector<SinkBox> boxes;
};

// Where the sinks are, binned along x for a quick look-up (a screen has a box per gap).
struct SinkIndex {
  double x0 = 0.0, inv_w = 0.0;
  std::vector<std::vector<std::pair<std::uint32_t, SinkBox>>> bins;  // (sink, box) per x bin
  std::vector<double> bin_top;  // the highest box top in each bin
  double z_top = -1e300;        // highest box top
};
SinkIndex index_sinks(const std::vector<Sink>& sinks);

// The sink holding x (the first in model order), or -1. Inline, with the bin's own top as an
// early out: every particle asks at every step, and most sit above the boxes of their bin (a
// screen's boxes reach the line of the roll axes, the pellets on the rolls are above it).
inline int find_sink(const SinkIndex& ix, const Vec3& x) {
  if (ix.bins.empty() || x.z > ix.z_top || x.x < ix.x0) return -1;
  const auto q = static_cast<std::size_t>((x.x - ix.x0) * ix.inv_w);
  if (q > ix.bins.size()) return -1;
  const std::size_t qb = std::min(q, ix.bins.size() - 1);  // q == size: the last edge
  if (x.z > ix.bin_top[qb]) return -1;
  int best = -1;
  for (const auto& [k, b] : ix.bins[qb])
    if (x.x >= b.min.x && x.x <= b.max.x && x.y >= b.min.y && x.y <= b.max.y && x.z >= b.min.z &&
        x.z <= b.max.z && (best < 0 || static_cast<int>(k) < best))
      best = static_cast<int>(k);
  return best;
}

// Running state of a factory.
struct FactoryState {
  std::mt19937_64 rng;
  double inserted_kg = 0.0;
  std::uint64_t inserted = 0;
  std::vector<double> class_kg;            // (nclass)
  std::vector<std::uint64_t> class_count;  // (nclass)
  double next_batch = 0.0;                 // s
  // s, from when the rate is owed: the factory's start, or where a run started from another's
  // checkpoint (--from-checkpoint) took over the bed
  double owed_from = 0.0;
  double shortfall_kg = 0.0;  // mass it could not place at the last batch
};

// One particle collected by a sink.
struct SinkRecord {
  double time;
  std::uint32_t id;
  std::int32_t size_class;
  double diameter;  // m
  double mass;      // kg
  Vec3 pos;         // where it entered
  std::uint64_t flags =
      0;  // the particle's Particles::flags then (k_through_upper); 64 bits: no padding
};

struct SinkState {
  std::uint64_t count = 0;
  double kg = 0.0;
  std::vector<SinkRecord> records;  // in collection order (step, then particle id)
};

}  // namespace pdem
