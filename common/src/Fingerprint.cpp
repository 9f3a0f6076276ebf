#include "sinew/common/Fingerprint.hpp"

#include <fmt/format.h>
#include <gnu/libc-version.h>

#ifndef SINEW_CXX_FLAGS
#define SINEW_CXX_FLAGS ""
#endif
#ifndef SINEW_VERSION
#define SINEW_VERSION "unknown"
#endif

namespace sinew {
namespace {

std::string compiler() {
#if defined(__clang__)
  return fmt::format("clang {}.{}.{}", __clang_major__, __clang_minor__, __clang_patchlevel__);
#elif defined(__GNUC__)
  return fmt::format("gcc {}.{}.{}", __GNUC__, __GNUC_MINOR__, __GNUC_PATCHLEVEL__);
#else
  return "unknown";
#endif
}

// What the compiler was told to generate: the architecture, the vector and
// fused multiply-add instructions it may use anywhere (not only where the
// code asks for them at run time), fast-math, and the flags of the build.
std::string target() {
  std::string out;
#if defined(__x86_64__)
  out = "x86_64";
#elif defined(__aarch64__)
  out = "aarch64";
#else
  out = "other";
#endif
#if defined(__SSE4_2__)
  out += " sse4.2";
#endif
#if defined(__AVX__)
  out += " avx";
#endif
#if defined(__AVX2__)
  out += " avx2";
#endif
#if defined(__FMA__) || defined(__FP_FAST_FMA)
  out += " fma";
#endif
#if defined(__FAST_MATH__)
  out += " fast-math";
#endif
  out += fmt::format(" flt-eval-method={}", __FLT_EVAL_METHOD__);
  const std::string flags = SINEW_CXX_FLAGS;
  if (!flags.empty())
    out += " flags=" + flags;
  return out;
}

// The CPU features the kernels choose by at run time (the NEAT network's
// AVX2 path, common/src/neat/NetworkAvx2.cpp) and those libm's own
// dispatch chooses by (its FMA variants of exp, log, pow, sin).
std::string cpu_features() {
  std::string out;
#if defined(__x86_64__)
  __builtin_cpu_init();
  const auto add = [&out](const char* name, bool present) {
    if (present)
      out += (out.empty() ? "" : " ") + std::string(name);
  };
  add("sse4.2", __builtin_cpu_supports("sse4.2"));
  add("avx", __builtin_cpu_supports("avx"));
  add("avx2", __builtin_cpu_supports("avx2"));
  add("fma", __builtin_cpu_supports("fma"));
  add("avx512f", __builtin_cpu_supports("avx512f"));
#endif
  return out.empty() ? "none" : out;
}

}  // namespace

v1::BuildFingerprint build_fingerprint() {
  v1::BuildFingerprint f;
  f.set_sinew_version(SINEW_VERSION);
  f.set_compiler(compiler());
  f.set_libc(std::string("glibc ") + gnu_get_libc_version());
  f.set_cpu_features(cpu_features());
  f.set_target(target());
  return f;
}

std::vector<std::string> fingerprint_differences(const v1::BuildFingerprint& a,
                                                 const v1::BuildFingerprint& b) {
  std::vector<std::string> out;
  const auto* descriptor = v1::BuildFingerprint::descriptor();
  const auto* reflection = v1::BuildFingerprint::GetReflection();
  for (int i = 0; i < descriptor->field_count(); ++i) {
    const auto* field = descriptor->field(i);
    const std::string x = reflection->GetString(a, field);
    const std::string y = reflection->GetString(b, field);
    if (!x.empty() && !y.empty() && x != y)
      out.push_back(fmt::format("{} ({} vs {})", field->name(), x, y));
  }
  return out;
}

std::string describe_fingerprint(const v1::BuildFingerprint& f) {
  std::string out = "sinew " + f.sinew_version();
  if (!f.ode_version().empty())
    out += fmt::format(", ODE {} ({})", f.ode_version(), f.ode_precision());
  out += fmt::format(", {}, {}, cpu {}, target {}", f.compiler(), f.libc(), f.cpu_features(),
                     f.target());
  if (!f.ode_configuration().empty())
    out += ", ODE config " + f.ode_configuration();
  return out;
}

bool set_fingerprint_field(v1::BuildFingerprint& fingerprint, const std::string& name,
                           const std::string& value) {
  const auto* field = v1::BuildFingerprint::descriptor()->FindFieldByName(name);
  if (field == nullptr)
    return false;
  v1::BuildFingerprint::GetReflection()->SetString(&fingerprint, field, value);
  return true;
}

bool set_fingerprint_field(v1::BuildFingerprint& fingerprint, const std::string& assignment) {
  const auto eq = assignment.find('=');
  return eq != std::string::npos &&
         set_fingerprint_field(fingerprint, assignment.substr(0, eq), assignment.substr(eq + 1));
}

}  // namespace sinew
