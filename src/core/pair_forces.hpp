// Particle-pair forces: every pair of the neighbour list gets this step's result in its own slot.
#pragma once

#include "core/model.hpp"
#include "core/state.hpp"

namespace pdem {

// How the contacts are evaluated. All give the same bits (tests/unit/pair_block_test.cpp):
// the block kernels gather the pairs in contact into blocks and run the law vectorised across
// them (core/pair_block.hpp), compiled for the baseline x86-64 of the build and, with GCC on
// x86-64, also for x86-64-v3 (AVX2) and x86-64-v4 (AVX-512); `block` is the widest this CPU runs.
// `scalar` runs contact_law() pair by pair, the reference.
enum class PairKernel { block, scalar, block_baseline, block_x86_64_v3, block_x86_64_v4 };

bool pair_kernel_supported(PairKernel kernel);
// The kernel `block` stands for on this CPU, and a name for it (run.json's "pair_kernel").
PairKernel best_pair_kernel();
const char* pair_kernel_name(PairKernel kernel);

void pair_forces(const Model& model, State& state, PairKernel kernel = PairKernel::block);

}  // namespace pdem
