#pragma once

#include <cstdint>
#include <span>

#include "sinew/master/evolution/neat/Neat.hpp"

namespace sinew::neat {

// NEAT 1.2.1's choice of the one genome a generation whose solve test is
// run (pole2_epoch, the double pole without velocities), on an evaluated
// generation (fitness[i] of population.genomes[i], counted as the epoch
// counts it: NaN, infinities and values <= 0 as 1e-10):
//   1. a species whose best member now beats the species' best ever
//      (Species::best_fitness, which the next epoch raises) becomes
//      unchecked; a new species starts unchecked;
//   2. species are ordered by their best member, best first (ties: the
//      population's species order);
//   3. the first unchecked species is chosen, else the first; it becomes
//      checked;
//   4. its champion is tested: its best member (ties: the first member).
// So an unchanged elite is tested once, and a species is tested again only
// after it improves. Returns the champion's index into population.genomes.
// Draws no random numbers and changes nothing but Species::checked, so the
// evolution is the same whether or not it is called. Throws sinew::Error if
// the fitness vector does not fit the population.
std::uint32_t champion_to_test(Population& population, std::span<const double> fitness);

}  // namespace sinew::neat
