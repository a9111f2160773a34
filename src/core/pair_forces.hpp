// Particle-pair forces: every pair of the neighbour list gets this step's result in its own slot.
#pragma once

#include "core/model.hpp"
#include "core/state.hpp"

namespace pdem {

// How the contacts are evaluated. Both give the same bits (tests/unit/pair_block_test.cpp):
// `block` gathers the pairs in contact into blocks and runs the law vectorised across them
// (core/pair_block.hpp); `scalar` runs contact_law() pair by pair, the reference.
enum class PairKernel { block, scalar };

void pair_forces(const Model& model, State& state, PairKernel kernel = PairKernel::block);

}  // namespace pdem
