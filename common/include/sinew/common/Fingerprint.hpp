#pragma once

#include <string>
#include <vector>

#include "sinew/v1/wire.pb.h"

namespace sinew {

// This build as far as its floating-point results go (docs/reliability.md,
// "Determinism across machines"): Sinew's version, the compiler and its
// target and floating-point flags, the C library (libm) and the CPU features
// the kernels use. ODE's fields stay empty: the worker, which links ODE,
// fills them (the master does not link it).
v1::BuildFingerprint build_fingerprint();

// The fields in which two fingerprints differ, each as
// "compiler (gcc 12.2.0 vs clang 14.0.6)". A field empty on either side
// (unknown, e.g. ODE's on the master) is not a difference.
std::vector<std::string> fingerprint_differences(const v1::BuildFingerprint& a,
                                                 const v1::BuildFingerprint& b);

// One line: "sinew 0.1.0, ODE 0.16.2 (double), gcc 12.2.0, glibc 2.36, ...".
std::string describe_fingerprint(const v1::BuildFingerprint& fingerprint);

// Sets the string field `name` of a fingerprint (e.g. "compiler"); false if
// there is no such field. For the worker's test-only override.
bool set_fingerprint_field(v1::BuildFingerprint& fingerprint, const std::string& name,
                           const std::string& value);
// The same from "name=value"; false if it is not that, or names no field.
bool set_fingerprint_field(v1::BuildFingerprint& fingerprint, const std::string& assignment);

}  // namespace sinew
