#pragma once

#include "sinew/common/Random.hpp"
#include "sinew/common/neat/Genome.hpp"
#include "sinew/master/evolution/neat/InnovationHistory.hpp"
#include "sinew/master/evolution/neat/Settings.hpp"

namespace sinew::neat {

// NEAT's mutations. Each takes a valid genome and leaves it valid (see
// validate()); a structural one that finds nothing to do returns false and
// leaves the genome unchanged. Every random choice draws from `rng`.

// MultiNEAT's weight mutation (2024): severe with probability
// mutate_weights_severe_prob. Then each link draws one uniform and changes
// with probability weight_mutation_rate: severe, to uniform in
// [-max_weight, max_weight]; otherwise replaced, with probability
// weight_replacement_rate, by (u1 - u2) x weight_replacement_max_power, else
// moved by (u1 - u2) x weight_mutation_max_power, then clamped. Returns
// whether any weight changed (MultiNEAT's did_mutate).
bool mutate_weights_multineat(Genome& genome, const Settings& settings, Rng& rng);

// NEAT 1.2.1's mutate_link_weights(weight_mut_power, 1.0, GAUSSIAN):
// severe with probability 1/2. Each link then draws d uniform in
// [-power, power] and u uniform, and is moved by d if u > p, set to d if
// p >= u > q, kept otherwise, with (p, q) = (0.3, 0.1) if severe, (0.5, 0.3)
// for the last 20% of links of a genome of at least 10, else (0, 0)
// (always moved); then clamped to +-max_weight.
void mutate_weights_stanley(Genome& genome, const Settings& settings, Rng& rng);

// Splits a uniformly chosen enabled link that is neither from the bias nor
// a self-loop: the link goes (MultiNEAT) or is disabled (Stanley), a hidden
// neuron (hidden_activation) comes with a link in of weight 1 and a link
// out of the old weight, both keeping the old link's recurrent flag.
// Numbers from `history.split`. False if no link qualifies.
bool add_neuron(Genome& genome, InnovationHistory& history, const Settings& settings, Rng& rng);

// Adds a link. One uniform decides recurrent (recurrent_prob), and then one
// a self-loop (recurrent_loop_prob). A self-loop goes on a uniformly chosen
// output or hidden neuron that has none. Otherwise up to link_tries pairs
// are drawn (source, then target, uniform over the allowed neurons) until
// one is new and of the wanted kind:
//   forward: from an input, the bias or a hidden neuron to an output or a
//     hidden neuron, closing no cycle of non-recurrent links;
//   recurrent: between output or hidden neurons, from an output or closing
//     a cycle of non-recurrent links.
// The weight: (u1 - u2) x weight_replacement_max_power under MultiNEAT,
// uniform in [-1, 1] under Stanley (NEAT 1.2.1), clamped. Numbers from
// `history.link`. False if nothing was found.
bool add_link(Genome& genome, InnovationHistory& history, const Settings& settings, Rng& rng);

// Removes a link (MultiNEAT's remove-link mutation): up to link_tries
// uniformly drawn links, the first whose loss leaves no hidden neuron
// without a link in or a link out (disabled links count as links). False if the genome has fewer
// than 2 links or no draw qualified.
bool remove_link(Genome& genome, const Settings& settings, Rng& rng);

// NEAT 1.2.1's mutate_toggle_enable(1): a uniformly chosen link's enabled
// flag flips, except that an enabled link is disabled only if another
// enabled link leaves the same neuron. Returns whether a flag changed.
bool toggle_enable(Genome& genome, Rng& rng);

// NEAT 1.2.1's mutate_gene_reenable: the first disabled link (lowest
// innovation) is enabled. False if every link is enabled. Draws nothing.
bool reenable_link(Genome& genome);

// kEnable: only enabled flags changed (toggle_enable, reenable_link).
enum class Mutation { kNone, kAddNeuron, kAddLink, kRemoveLink, kWeights, kEnable };

// The vocabulary's mutation of one baby.
//   MultiNEAT: exactly one mutation, drawn by roulette in proportion to
//     add_neuron_prob, add_link_prob, remove_link_prob, mutate_weights_prob;
//     one that fails (a weight mutation fails if it changed no weight) is
//     drawn again, at most 64 draws in all.
//   Stanley (NEAT 1.2.1): add a neuron with mutate_add_node_prob; else add a
//     link with mutate_add_link_prob; else, each independently and in this
//     order, mutate the weights with mutate_link_weights_prob, toggle_enable
//     with mutate_toggle_enable_prob and reenable_link with
//     mutate_gene_reenable_prob (no draw for a probability of 0).
// Returns the mutation made.
Mutation mutate(Genome& genome, InnovationHistory& history, const Settings& settings, Rng& rng);

}  // namespace sinew::neat
