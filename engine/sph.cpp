#include "engine/sph.hpp"

// GCC 12 warns inside its own AVX-512 headers (_mm512_undefined_*), which engine/simd.hpp
// includes through xsimd; the top-level CMakeLists.txt silences this for engine/passes.cpp, here
// it is done in the file (the pragmas must cover the headers' inline functions).
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "engine/error.hpp"
#include "engine/simd.hpp"

namespace blunt {

namespace {

constexpr std::uint8_t kFree = 0, kFixed = 1, kImage = 2;

// Failure codes (fail()).
enum : int {
  kBadPosition = 1,
  kBadVelocity = 2,
  kBadDensityIn = 3,
  kBadStateIn = 4,
  kBadDensity = 5,
  kBadState = 6,
  kBadForce = 7,
  kBadNewVelocity = 8,
};

bool finite3(double a, double b, double c) {
  return std::isfinite(a) && std::isfinite(b) && std::isfinite(c);
}

// sigma / rho^2 from the deviator, pressure and density (one formula for the rate pass's energy
// trapezoid and the derived arrays, so the two agree bit for bit).
template <class T>
Sym6<T> sigma_over_rho2(const Sym6<T>& s, const T& p, const T& rho) {
  const T ir2 = T(1.0) / (rho * rho);
  return {(s.xx - p) * ir2, (s.yy - p) * ir2, (s.zz - p) * ir2, s.xy * ir2, s.yz * ir2, s.zx * ir2};
}

// ---- lanes: one neighbour per lane ------------------------------------------------------------
#if BLUNT_ENABLE_SIMD
using Lane = simd::Batch;
constexpr std::size_t kW = simd::kLanes;
// Gathers one value per lane from base at kW consecutive list entries (the list is not aligned).
struct Gather {
#if defined(__AVX512F__)
  static_assert(kW == 8);
  __m256i vi;
  const std::int32_t* idx;
  explicit Gather(const std::int32_t* i)
      : vi(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(i))), idx(i) {}
  Lane operator()(const double* base) const { return Lane(_mm512_i32gather_pd(vi, base, 8)); }
#elif defined(__AVX2__)
  static_assert(kW == 4);
  __m128i vi;
  const std::int32_t* idx;
  explicit Gather(const std::int32_t* i)
      : vi(_mm_loadu_si128(reinterpret_cast<const __m128i*>(i))), idx(i) {}
  Lane operator()(const double* base) const { return Lane(_mm256_i32gather_pd(base, vi, 8)); }
#else
  const std::int32_t* idx;
  explicit Gather(const std::int32_t* i) : idx(i) {}
  Lane operator()(const double* base) const {
    alignas(64) double t[kW];
    for (std::size_t l = 0; l < kW; ++l) t[l] = base[idx[l]];
    return Lane::load_aligned(t);
  }
#endif
};
BLUNT_FORCE_INLINE double hsum(const Lane& b) { return xsimd::hadd(b); }
// out[k] = hsum(v[k]) for k < 8, bit for bit: on AVX-512 one transposed reduction (21 shuffles
// and adds for the 8 sums, against about 6 each) with xsimd::hadd's tree, ((x0 + x4) + (x2 +
// x6)) + ((x1 + x5) + (x3 + x7)) (why: the 15 sums of the rate pass and 8 of the force pass per
// particle)
BLUNT_FORCE_INLINE void hsum8(const Lane* v, double* out) {
#if defined(__AVX512F__)
  // offset 4: row pairs (0,2) (4,6) (1,3) (5,7), each row's x_i + x_{i+4} in one 256-bit half
  const auto half = [](const Lane& a, const Lane& b) {
    return _mm512_add_pd(_mm512_shuffle_f64x2(a, b, 0x44), _mm512_shuffle_f64x2(a, b, 0xEE));
  };
  const __m512d p02 = half(v[0], v[2]), p46 = half(v[4], v[6]);
  const __m512d p13 = half(v[1], v[3]), p57 = half(v[5], v[7]);
  // offset 2: rows (0 2 4 6) and (1 3 5 7), each row's pair (r0 + r2, r1 + r3) in a 128-bit lane
  const __m512d qe = _mm512_add_pd(_mm512_shuffle_f64x2(p02, p46, 0x88),
                                   _mm512_shuffle_f64x2(p02, p46, 0xDD));
  const __m512d qo = _mm512_add_pd(_mm512_shuffle_f64x2(p13, p57, 0x88),
                                   _mm512_shuffle_f64x2(p13, p57, 0xDD));
  // offset 1: lane 2j row 2j, lane 2j + 1 row 2j + 1
  _mm512_storeu_pd(out, _mm512_add_pd(_mm512_unpacklo_pd(qe, qo), _mm512_unpackhi_pd(qe, qo)));
#else
  for (std::size_t k = 0; k < 8; ++k) out[k] = hsum(v[k]);
#endif
}
// Bit l set where lane l of the comparison holds.
inline unsigned lane_mask(const xsimd::batch_bool<double>& b) {
#if defined(__AVX512F__)
  return static_cast<unsigned>(static_cast<__mmask8>(b));
#elif defined(__AVX__)
  return static_cast<unsigned>(_mm256_movemask_pd(b));
#else
  return static_cast<unsigned>(_mm_movemask_pd(b));
#endif
}
inline double hmax(const Lane& b) {
  alignas(64) double t[kW];
  b.store_aligned(t);
  double m = t[0];
  for (std::size_t l = 1; l < kW; ++l) m = std::max(m, t[l]);
  return m;
}
// The 8 fields of the kW records rec[8 idx[l] ..] (64-byte aligned), one Lane per field.
// AVX-512: 8 aligned loads and an 8 x 8 transpose (24 shuffles), about 3 times cheaper than the 8
// gathers it replaces (a zmm gather costs ~8 cycles on these cores); elsewhere gathers.
struct Fields8 {
  Lane f[8];
};
// record j of rec (8 doubles each); why the unsigned 64-bit offset: one zero-extending load and
// a shift per index (a 32-bit 8 j, sign-extended and shifted again, took 4 instructions)
BLUNT_FORCE_INLINE const double* rec_at(const double* rec, std::int32_t j) {
  return rec + (static_cast<std::size_t>(static_cast<std::uint32_t>(j)) << 3);
}
#if defined(__AVX512F__)
// The 8 x 8 transpose of r (rows) into out (columns) (engine/simd.hpp).
BLUNT_FORCE_INLINE void transpose8(const __m512d r0, const __m512d r1, const __m512d r2,
                                   const __m512d r3, const __m512d r4, const __m512d r5,
                                   const __m512d r6, const __m512d r7, Lane* out) {
  __m512d o[8];
  simd::transpose8x8(r0, r1, r2, r3, r4, r5, r6, r7, o);
  for (int k = 0; k < 8; ++k) out[k] = Lane(o[k]);
}
#endif
BLUNT_FORCE_INLINE Fields8 fetch8(const double* rec, const Gather& g) {
  Fields8 out;
#if defined(__AVX512F__)
  transpose8(_mm512_load_pd(rec_at(rec, g.idx[0])), _mm512_load_pd(rec_at(rec, g.idx[1])),
             _mm512_load_pd(rec_at(rec, g.idx[2])), _mm512_load_pd(rec_at(rec, g.idx[3])),
             _mm512_load_pd(rec_at(rec, g.idx[4])), _mm512_load_pd(rec_at(rec, g.idx[5])),
             _mm512_load_pd(rec_at(rec, g.idx[6])), _mm512_load_pd(rec_at(rec, g.idx[7])), out.f);
#else
  for (std::size_t k = 0; k < 8; ++k) {
    alignas(64) double t[kW];
    for (std::size_t l = 0; l < kW; ++l) t[l] = rec[8 * static_cast<std::size_t>(g.idx[l]) + k];
    out.f[k] = Lane::load_aligned(t);
  }
#endif
  return out;
}
// The inverse of fetch8: field k of the records i .. i + kW - 1 from f.f[k].
BLUNT_FORCE_INLINE void store8(double* rec, std::size_t i, const Fields8& f) {
#if defined(__AVX512F__)
  Lane r[8];
  transpose8(f.f[0], f.f[1], f.f[2], f.f[3], f.f[4], f.f[5], f.f[6], f.f[7], r);
  for (std::size_t k = 0; k < 8; ++k) r[k].store_aligned(rec + 8 * (i + k));
#else
  for (std::size_t k = 0; k < 8; ++k) {
    alignas(64) double t[kW];
    f.f[k].store_aligned(t);
    for (std::size_t l = 0; l < kW; ++l) rec[8 * (i + l) + k] = t[l];
  }
#endif
}
#else
using Lane = double;
constexpr std::size_t kW = 1;
struct Gather {
  std::int32_t j;
  explicit Gather(const std::int32_t* idx) : j(*idx) {}
  double operator()(const double* base) const { return base[j]; }
};
inline double hsum(double b) { return b; }
inline void hsum8(const double* v, double* out) {
  for (std::size_t k = 0; k < 8; ++k) out[k] = v[k];
}
inline double hmax(double b) { return b; }
inline unsigned lane_mask(bool b) { return b ? 1u : 0u; }
struct Fields8 {
  double f[8];
};
BLUNT_FORCE_INLINE Fields8 fetch8(const double* rec, const Gather& g) {
  Fields8 out;
  for (std::size_t k = 0; k < 8; ++k) out.f[k] = rec[8 * static_cast<std::size_t>(g.j) + k];
  return out;
}
#endif

// Calls body(Gather, lanes, valid) for the list in groups of kW (lanes: the group's kW list
// entries, valid: how many of them are real); the last group is padded with the particle's own
// index, whose pair terms are exactly zero (x_ij = 0, v_ij = 0; kernels/sph_physics.hpp).
template <class Body>
BLUNT_FORCE_INLINE void for_each_group(const std::int32_t* list, std::size_t count,
                                       std::int32_t self, Body&& body) {
  std::size_t k = 0;
  for (; k + kW <= count; k += kW) body(Gather(list + k), list + k, kW);
  if (k < count) {
    alignas(64) std::int32_t pad[kW];
#if BLUNT_ENABLE_SIMD && defined(__AVX512F__) && defined(__AVX512VL__)
    // why a masked load: the per-lane conditional copy was a branch per lane and 8 narrow
    // stores read back by one wide load (no store forwarding)
    const auto m = static_cast<__mmask8>((1u << (count - k)) - 1u);
    _mm256_store_si256(reinterpret_cast<__m256i*>(pad),
                       _mm256_mask_loadu_epi32(_mm256_set1_epi32(self), m, list + k));
#else
    for (std::size_t l = 0; l < kW; ++l) pad[l] = k + l < count ? list[k + l] : self;
#endif
    body(Gather(pad), static_cast<const std::int32_t*>(pad), count - k);
  }
}

// Writes the entries of the list whose bits are set in mask (one byte per group of kW entries,
// bit l for entry l of the group) to out, in list order; returns how many. out has room for
// count + kW (each group stores kW entries, of which the live ones count). AVX-512: the group's
// compress in a register and one unaligned store (the compress to memory is microcoded on
// AMD Zen 4/5).
BLUNT_FORCE_INLINE std::size_t compact_live(const std::int32_t* list, std::size_t count,
                                            const std::uint8_t* mask, std::int32_t* out) {
  std::size_t np = 0;
  for (std::size_t k = 0, g = 0; k < count; k += kW, ++g) {
    const unsigned m = mask[g];
#if BLUNT_ENABLE_SIMD && defined(__AVX512F__) && defined(__AVX512VL__)
    const __m256i v =
        k + kW <= count
            ? _mm256_loadu_si256(reinterpret_cast<const __m256i*>(list + k))
            : _mm256_maskz_loadu_epi32(static_cast<__mmask8>((1u << (count - k)) - 1u), list + k);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + np),
                        _mm256_maskz_compress_epi32(static_cast<__mmask8>(m), v));
    np += static_cast<std::size_t>(__builtin_popcount(m));
#else
    for (std::size_t l = 0; l < kW && k + l < count; ++l)
      if (m >> l & 1u) out[np++] = list[k + l];
#endif
  }
  return np;
}

}  // namespace

// ---- materials ----------------------------------------------------------------------------------

SphMaterial SphMaterial::from_young(double rho0, double young, double poisson,
                                    const std::string& name) {
  SphMaterial m;
  m.name = name;
  m.density = rho0;
  m.bulk_modulus = young / (3.0 * (1.0 - 2.0 * poisson));
  m.shear_modulus = young / (2.0 * (1.0 + poisson));
  return m;
}

SphMaterial SphMaterial::fluid(double rho0, double c0, SphEos eos, const std::string& name) {
  SphMaterial m;
  m.name = name;
  m.density = rho0;
  m.bulk_modulus = rho0 * c0 * c0;
  m.eos = eos;
  return m;
}

double SphMaterial::wave_speed() const {
  return std::sqrt((bulk_modulus + 4.0 / 3.0 * shear_modulus) / density);
}

// ---- set-up -------------------------------------------------------------------------------------

SphSystem::SphSystem(ParticleStore& ps, std::vector<SphMaterial> materials,
                     const SphOptions& options)
    : ps_(ps), materials_(std::move(materials)), opt_(options) {
  const auto bad = [](const std::string& what) { throw InputError("sph options: " + what); };
  if (!(opt_.alpha >= 0.0) || !(opt_.beta >= 0.0) || !(opt_.eta2 > 0.0))
    bad("alpha and beta must be >= 0 and eta2 > 0");
  if (!(opt_.cfl > 0.0) || !(opt_.force_dt >= 0.0)) bad("cfl must be > 0 and force_dt >= 0");
  if (!(opt_.skin_ratio >= 0.0) || !std::isfinite(opt_.skin_ratio)) bad("skin_ratio must be >= 0");
  if (opt_.artificial_stress && (!(opt_.art_eps >= 0.0) || opt_.art_n < 1 || opt_.art_n > 16))
    bad("art_eps must be >= 0 and art_n in 1..16");
  if (opt_.chunk < 1) bad("chunk must be >= 1");
  if (opt_.shepard_interval < 0) bad("shepard_interval must be >= 0");
  pair_ = {opt_.alpha, opt_.beta, opt_.eta2};
  force_bodies_ = make_force_bodies(std::make_index_sequence<16>{});
}

void SphSystem::set_images(std::vector<SphImage> images) {
  images_ = std::move(images);
  initialized_ = false;
}

std::size_t SphSystem::num_chunks() const { return (ps_.size() + opt_.chunk - 1) / opt_.chunk; }

void SphSystem::set_kinds() {
  const std::size_t n = ps_.size();
  kind_.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    kind_[i] = materials_[static_cast<std::size_t>(ps_.material[i])].fixed ? kFixed : kFree;
  free_like_.resize(n);
  for (std::size_t i = 0; i < n; ++i) free_like_[i] = kind_[i] == kFree;
  for (const SphImage& im : images_) {
    kind_[static_cast<std::size_t>(im.image)] = kImage;
    free_like_[static_cast<std::size_t>(im.image)] =
        free_like_[static_cast<std::size_t>(im.source)];
  }
  fixed_.clear();  // capacity kept: set_kinds() in the cycle (after a sort) allocates nothing
  for (std::size_t i = 0; i < n; ++i)
    if (kind_[i] == kFixed) fixed_.push_back(static_cast<std::int32_t>(i));
}

void SphSystem::compute_wref() {
  if (!opt_.artificial_stress) return;
  for (std::size_t i = 0; i < ps_.size(); ++i) {
    const double dp = std::cbrt(ps_.mass[i] / ps_.rho0[i]);  // the particle's initial spacing
    inv_wref_[i] = 1.0 / sph_kernel(opt_.kernel, dp * dp, ps_.h[i]).w;
  }
}

void SphSystem::initialize(Executor& ex) {
  ParticleStore& p = ps_;
  const std::size_t n = p.size();
  if (p.material.size() != n || p.ext_id.size() != n)
    throw InputError("sph: the particle store's arrays have different sizes");
  for (std::size_t k = 0; k < materials_.size(); ++k) {
    const SphMaterial& m = materials_[k];
    std::ostringstream s;
    s << "sph material " << k << (m.name.empty() ? "" : " '" + m.name + "'") << ": ";
    if (!(m.density > 0.0) || !std::isfinite(m.density))
      throw InputError(s.str() + "density must be finite and > 0 kg/m^3");
    if (!(m.bulk_modulus > 0.0) || !std::isfinite(m.bulk_modulus))
      throw InputError(s.str() + "bulk modulus must be finite and > 0 Pa");
    if (!(m.shear_modulus >= 0.0) || !std::isfinite(m.shear_modulus))
      throw InputError(s.str() + "shear modulus must be finite and >= 0 Pa");
    if (m.eos == SphEos::Tait && !(m.tait_gamma > 0.0))
      throw InputError(s.str() + "Tait exponent must be > 0");
    if (!finite3(m.velocity[0], m.velocity[1], m.velocity[2]))
      throw InputError(s.str() + "prescribed velocity must be finite");
  }
  mconst_.resize(materials_.size());
  for (std::size_t k = 0; k < materials_.size(); ++k) {
    const SphMaterial& m = materials_[k];
    mconst_[k] = {m.bulk_modulus / m.density, m.shear_modulus, m.tait_gamma, m.eos};
  }
  const auto bad_particle = [&](std::size_t i, const std::string& what) {
    std::ostringstream s;
    s << "sph: particle " << i << " (id " << p.ext_id[i] << ") " << what;
    throw InputError(s.str());
  };
  // images: each image once, never a source, never its own source; it takes its source's
  // material, mass, smoothing length and reference density
  std::vector<std::uint8_t> seen(n, 0);
  for (const SphImage& im : images_) {
    if (im.image < 0 || static_cast<std::size_t>(im.image) >= n || im.source < 0 ||
        static_cast<std::size_t>(im.source) >= n || im.image == im.source ||
        seen[static_cast<std::size_t>(im.image)] || !finite3(im.shift[0], im.shift[1], im.shift[2]))
      throw InputError("sph: image " + std::to_string(im.image) + " of source " +
                       std::to_string(im.source) + " is out of range, repeated or not finite");
    seen[static_cast<std::size_t>(im.image)] = 1;
  }
  for (const SphImage& im : images_)
    if (seen[static_cast<std::size_t>(im.source)])
      throw InputError("sph: particle " + std::to_string(im.source) +
                       " is an image and the source of another image");
  for (const SphImage& im : images_) {  // (the sources are checked below)
    const auto a = static_cast<std::size_t>(im.image), b = static_cast<std::size_t>(im.source);
    p.material[a] = p.material[b];
    p.mass[a] = p.mass[b];
    p.h[a] = p.h[b];
    p.rho0[a] = p.rho0[b];
    p.rho[a] = p.rho[b];
  }
  double h_max = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::int32_t mat = p.material[i];
    if (mat < 0 || static_cast<std::size_t>(mat) >= materials_.size())
      bad_particle(
          i, "has material " + std::to_string(mat) + " of " + std::to_string(materials_.size()));
    if (!(p.mass[i] > 0.0) || !std::isfinite(p.mass[i])) bad_particle(i, "has a mass <= 0 kg");
    if (!(p.h[i] > 0.0) || !std::isfinite(p.h[i])) bad_particle(i, "has a smoothing length <= 0 m");
    if (!(p.rho[i] > 0.0) || !std::isfinite(p.rho[i])) bad_particle(i, "has a density <= 0");
    if (!finite3(p.x[i], p.y[i], p.z[i])) bad_particle(i, "has a non-finite position");
    if (!finite3(p.vx[i], p.vy[i], p.vz[i])) bad_particle(i, "has a non-finite velocity");
    if (!(p.rho0[i] > 0.0) || !std::isfinite(p.rho0[i]))
      p.rho0[i] = materials_[static_cast<std::size_t>(mat)].density;
    h_max = std::max(h_max, p.h[i]);
  }
  set_kinds();

  // buffers (sized once: the cycle allocates nothing)
  c_.assign(n, 0.0);
  rec_a_.assign(8 * n, 0.0);
  rec_b_.assign(8 * n, 0.0);
  rec_r_.assign(opt_.artificial_stress || opt_.gradient_correction ? 8 * n : 0, 0.0);
  for (auto& a : rs_prev_) a.assign(opt_.artificial_stress ? n : 0, 0.0);
  inv_wref_.assign(opt_.artificial_stress ? n : 0, 0.0);
  rho_shep_.assign(opt_.shepard_interval > 0 ? n : 0, 0.0);
  for (std::size_t k = 0; k < 6; ++k)
    corr_[k].assign(opt_.gradient_correction ? n : 0, k < 3 ? 1.0 : 0.0);
  p22_.assign(opt_.gradient_correction ? n : 0, 0.0);
  for (auto& a : rsum_) a.assign(n, 0.0);
  upd_.assign(n, 0);
  dt_mu_.assign(n, 0.0);
  dt_a2_.assign(n, 0.0);
  chunk_.assign(num_chunks(), ChunkResult{});
  last_perm_.reserve(n);
  inv_perm_.resize(n);

  for (std::size_t i = 0; i < n; ++i) {
    if (kind_[i] == kFixed) {
      const auto& v = materials_[static_cast<std::size_t>(p.material[i])].velocity;
      p.vx[i] = v[0];
      p.vy[i] = v[1];
      p.vz[i] = v[2];
    }
    if (kind_[i] != kImage)
      p.p[i] = sph_pressure(mconst_[static_cast<std::size_t>(p.material[i])], p.rho[i], p.rho0[i]);
  }
  sync_image_motion();
  sync_image_state();
  compute_wref();
  for (std::size_t i = 0; i < n; ++i) derived(i);
  if (opt_.artificial_stress)  // R at t_0 (the first cycle has dt_prev = 0 anyway)
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t k = 0; k < 6; ++k) rs_prev_[k][i] = rec_r_[8 * i + k];
  // why: one smoothing length, mass and reference density (a lattice fill of one material)
  // spare three gathers per pair and the division in h_ij
  const auto same = [](const AlignedVector<double>& a) {
    return std::all_of(a.begin(), a.end(), [&](double v) { return v == a[0]; });
  };
  uniform_ = n > 0 && same(p.h) && same(p.mass) && same(p.rho0);
  act_cnt_.assign(n, -1);

  NeighbourParams np;
  np.support_factor = kSphSupport;
  np.skin = opt_.skin_ratio * h_max;
  np.chunk = opt_.chunk;
  nb_ = SphNeighbours(np);
  initialized_ = true;
  dt_stable_ = std::numeric_limits<double>::infinity();
  dt_particle_ = -1;
  kinetic_n_ = w_acc_ = w_n_ = 0.0;
  cycles_run_ = 0;
  sub_time_ = 0.0;
  sub_count_ = 0;
  sub_interval_ = 0.0;
  sub_slope_ = false;
  try {
    if (opt_.sort_on_rebuild)
      permute_and_build(ex);
    else
      build_lists(ex);
  } catch (const std::runtime_error& e) {
    throw InputError(e.what());
  }
  size_act_mask();
}

void SphSystem::derived(std::size_t i) { derived_t<double>(i); }

void SphSystem::sync_image_state() {
  ParticleStore& p = ps_;
  for (const SphImage& im : images_) {
    const auto a = static_cast<std::size_t>(im.image), b = static_cast<std::size_t>(im.source);
    p.rho[a] = p.rho[b];
    p.drho[a] = p.drho[b];
    p.p[a] = p.p[b];
    p.sxx[a] = p.sxx[b];
    p.syy[a] = p.syy[b];
    p.szz[a] = p.szz[b];
    p.sxy[a] = p.sxy[b];
    p.syz[a] = p.syz[b];
    p.szx[a] = p.szx[b];
    p.e[a] = p.e[b];
    p.de[a] = p.de[b];
    // the derived arrays too (copied, not recomputed: the artificial stress costs eigenvalues)
    c_[a] = c_[b];
    std::copy_n(rec_b_.data() + 8 * b, 8, rec_b_.data() + 8 * a);
    if (!rec_r_.empty()) std::copy_n(rec_r_.data() + 8 * b, 8, rec_r_.data() + 8 * a);
    if (opt_.artificial_stress && !opt_.gradient_correction) rec_r_[8 * a + 6] = inv_wref_[a];
    if (opt_.gradient_correction) {
      for (auto& arr : corr_) arr[a] = arr[b];
      p22_[a] = p22_[b];
    }
  }
}

void SphSystem::sync_image_motion() {
  ParticleStore& p = ps_;
  for (const SphImage& im : images_) {
    const auto a = static_cast<std::size_t>(im.image), b = static_cast<std::size_t>(im.source);
    p.x[a] = p.x[b] + im.shift[0];
    p.y[a] = p.y[b] + im.shift[1];
    p.z[a] = p.z[b] + im.shift[2];
    p.vx[a] = p.vx[b];
    p.vy[a] = p.vy[b];
    p.vz[a] = p.vz[b];
    p.fx[a] = p.fy[a] = p.fz[a] = 0.0;
  }
}

// ---- neighbours and permutation
// ------------------------------------------------------------------

void SphSystem::permute_and_build(Executor& ex) {
  const std::span<const std::int32_t> perm = nb_.sort_permutation(ps_);
  const std::size_t n = perm.size();
  bool identity = true;
  for (std::size_t k = 0; k < n && identity; ++k)
    identity = perm[k] == static_cast<std::int32_t>(k);
  if (!identity) {
    last_perm_.assign(perm.begin(), perm.end());  // capacity reserved at initialize()
    apply_permutation(ps_, last_perm_, perm_scratch_);
    // the one per-particle array besides the store that lives from cycle to cycle
    if (opt_.artificial_stress)
      for (AlignedVector<double>& a : rs_prev_) {
        perm_scratch_.d.resize(n);
        for (std::size_t k = 0; k < n; ++k)
          perm_scratch_.d[k] = a[static_cast<std::size_t>(last_perm_[k])];
        a.swap(perm_scratch_.d);
      }
    for (std::size_t k = 0; k < n; ++k)
      inv_perm_[static_cast<std::size_t>(last_perm_[k])] = static_cast<std::int32_t>(k);
    for (SphImage& im : images_) {
      im.image = inv_perm_[static_cast<std::size_t>(im.image)];
      im.source = inv_perm_[static_cast<std::size_t>(im.source)];
    }
    set_kinds();
    // (the derived arrays need no permutation: the rate pass, the boundary pass and the image
    // copies rewrite every one before the force pass reads it)
    compute_wref();
    ++permutations_;
  }
  build_lists(ex);
  size_act_mask();  // (grows geometrically, like the lists)
}

void SphSystem::build_lists(Executor& ex) {
  nb_.build(ps_, ex);
  list_ref_[0].assign(ps_.x.begin(), ps_.x.end());  // (capacity kept: no allocation once grown)
  list_ref_[1].assign(ps_.y.begin(), ps_.y.end());
  list_ref_[2].assign(ps_.z.begin(), ps_.z.end());
}

SphState SphSystem::save_state() const {
  SphState s;
  s.rs_prev = rs_prev_;
  s.list_ref = list_ref_;
  s.images = images_;
  for (const SphMaterial& m : materials_) s.material_velocity.push_back(m.velocity);
  s.cycle = cycle_;
  s.cycles_run = cycles_run_;
  s.permutations = permutations_;
  s.dt_particle = dt_particle_;
  s.time = time_;
  s.dt_stable = dt_stable_;
  s.kinetic_n = kinetic_n_;
  s.w_acc = w_acc_;
  s.w_n = w_n_;
  s.held = held_;
  s.sub_time = sub_time_;
  s.sub_count = sub_count_;
  if (sub_slope_) s.prev_held = prev_held_;
  s.sub_interval = sub_interval_;
  return s;
}

void SphSystem::restore_state(Executor& ex, const SphState& s) {
  if (!initialized_) throw std::logic_error("SphSystem::restore_state before initialize()");
  const std::size_t n = ps_.size();
  const auto bad = [](const std::string& what) { throw InputError("sph state: " + what); };
  if (ps_.material.size() != n || ps_.ext_id.size() != n)
    bad("the particle store's arrays have different sizes");
  for (std::size_t i = 0; i < n; ++i)
    if (ps_.material[i] < 0 || static_cast<std::size_t>(ps_.material[i]) >= materials_.size())
      bad("particle " + std::to_string(i) + " has material " + std::to_string(ps_.material[i]));
  for (const auto& a : s.list_ref)
    if (a.size() != n)
      bad("list positions for " + std::to_string(a.size()) + " particles, not " +
          std::to_string(n));
  const std::size_t nr = opt_.artificial_stress ? n : 0;
  for (const auto& a : s.rs_prev)
    if (a.size() != nr) bad("artificial stress for " + std::to_string(a.size()) + " particles");
  if (s.material_velocity.size() != materials_.size())
    bad(std::to_string(s.material_velocity.size()) + " material velocities for " +
        std::to_string(materials_.size()) + " materials");
  for (const SphImage& im : s.images)
    if (im.image < 0 || static_cast<std::size_t>(im.image) >= n || im.source < 0 ||
        static_cast<std::size_t>(im.source) >= n)
      bad("image " + std::to_string(im.image) + " of source " + std::to_string(im.source) +
          " is out of range");
  images_ = s.images;
  for (std::size_t k = 0; k < materials_.size(); ++k)
    materials_[k].velocity = s.material_velocity[k];
  set_kinds();
  compute_wref();
  const auto same = [](const AlignedVector<double>& a) {
    return std::all_of(a.begin(), a.end(), [&](double v) { return v == a[0]; });
  };
  uniform_ = n > 0 && same(ps_.h) && same(ps_.mass) && same(ps_.rho0);
  for (std::size_t k = 0; k < 6; ++k) rs_prev_[k].assign(s.rs_prev[k].begin(), s.rs_prev[k].end());
  // why build at the saved positions: a list is a function of the positions (and h, constant)
  // at its build, so this gives the lists the saved run used, bit for bit (their order sets the
  // summation order), and needs_rebuild() fires at the same cycle as it would have
  for (std::size_t d = 0; d < 3; ++d)
    list_ref_[d].assign(s.list_ref[d].begin(), s.list_ref[d].end());
  std::array<AlignedVector<double>*, 3> xyz{&ps_.x, &ps_.y, &ps_.z};
  for (std::size_t d = 0; d < 3; ++d) xyz[d]->swap(list_ref_[d]);
  try {
    nb_.build(ps_, ex);
  } catch (const std::runtime_error& e) {
    for (std::size_t d = 0; d < 3; ++d) xyz[d]->swap(list_ref_[d]);
    throw InputError(std::string("sph state: ") + e.what());
  }
  for (std::size_t d = 0; d < 3; ++d) xyz[d]->swap(list_ref_[d]);
  size_act_mask();
  act_cnt_.assign(n, -1);
  last_perm_.clear();
  cycle_ = s.cycle;
  cycles_run_ = s.cycles_run;
  permutations_ = s.permutations;
  dt_particle_ = s.dt_particle;
  time_ = s.time;
  dt_stable_ = s.dt_stable;
  kinetic_n_ = s.kinetic_n;
  w_acc_ = s.w_acc;
  w_n_ = s.w_n;
  for (const auto& a : s.held)
    if (a.size() != 0 && a.size() != n)
      bad("held forces for " + std::to_string(a.size()) + " particles, not " + std::to_string(n));
  for (const auto& a : s.prev_held)
    if (a.size() != 0 && a.size() != n)
      bad("previous held forces for " + std::to_string(a.size()) + " particles, not " +
          std::to_string(n));
  if (!(s.sub_time >= 0.0) || s.sub_count < 0 || !(s.sub_interval >= 0.0))
    bad("negative subcycling interval");
  held_ = s.held;
  sub_time_ = s.sub_time;
  sub_count_ = s.sub_count;
  prev_held_ = s.prev_held;
  sub_interval_ = s.sub_interval;
  sub_slope_ = prev_held_[0].size() == n && held_[0].size() == n && sub_interval_ > 0.0;
}

// Particle i's groups of kW list entries are ceil(len_i / kW); their mask bytes start at
// floor((ptr_i + (kW - 1) i) / kW), which leaves room for them before particle i + 1's:
// floor(a + b) >= floor(a) + floor(b) with a = (ptr_i + (kW - 1) i) / kW, b = (len_i + kW - 1) / kW.
std::size_t SphSystem::act_base(std::size_t i) const {
  return (static_cast<std::size_t>(nb_.ptr()[i]) + (kW - 1) * i) / kW;
}

void SphSystem::size_act_mask() {
  act_mask_.resize((nb_.num_entries() + (kW - 1) * ps_.size()) / kW + 1);
}

void SphSystem::sort_by_cell(Executor& ex) {
  if (!initialized_) throw std::logic_error("SphSystem::sort_by_cell before initialize()");
  permute_and_build(ex);
}

void SphSystem::update_neighbours(Executor& ex) {
  if (nb_.needs_rebuild(ps_)) rebuild_neighbours(ex);
}

void SphSystem::rebuild_neighbours(Executor& ex) {
  if (!initialized_) throw std::logic_error("SphSystem::rebuild_neighbours before initialize()");
  try {
    if (opt_.sort_on_rebuild)
      permute_and_build(ex);
    else
      build_lists(ex);
    size_act_mask();
  } catch (const std::runtime_error& e) {
    std::ostringstream s;
    s << e.what() << " at cycle " << cycle_ << ", time " << time_ << " s";
    throw SolverFailure(s.str(), cycle_, time_);
  }
}

// ---- failure
// ----------------------------------------------------------------------------------------

void SphSystem::fail(std::size_t i, int code) const {
  const ParticleStore& p = ps_;
  const auto mat = static_cast<std::size_t>(p.material[i]);
  std::ostringstream s;
  s << "sph: particle " << i << " (id " << p.ext_id[i] << ", material " << mat;
  if (mat < materials_.size() && !materials_[mat].name.empty())
    s << " '" << materials_[mat].name << "'";
  s << ") ";
  switch (code) {
    case kBadPosition:
      s << "has a non-finite position (" << p.x[i] << ", " << p.y[i] << ", " << p.z[i] << ") m";
      break;
    case kBadVelocity:
      s << "has a non-finite velocity (" << p.vx[i] << ", " << p.vy[i] << ", " << p.vz[i]
        << ") m/s";
      break;
    case kBadDensityIn:
      s << "has a density of " << p.rho[i] << " kg/m^3";
      break;
    case kBadStateIn:
      s << "has a non-finite stress, pressure or internal energy";
      break;
    case kBadDensity:
      s << "reached a density of " << p.rho[i] << " kg/m^3 (must stay finite and > 0)";
      break;
    case kBadState:
      s << "reached a non-finite stress, pressure or internal energy (density " << p.rho[i]
        << " kg/m^3)";
      break;
    case kBadForce:
      s << "has a non-finite force (" << p.fx[i] << ", " << p.fy[i] << ", " << p.fz[i] << ") N";
      break;
    default:
      s << "reached a non-finite velocity (" << p.vx[i] << ", " << p.vy[i] << ", " << p.vz[i]
        << ") m/s (its force: " << p.fx[i] << ", " << p.fy[i] << ", " << p.fz[i] << " N)";
      break;
  }
  s << " at cycle " << cycle_ << ", time " << time_ << " s";
  throw SolverFailure(s.str(), cycle_, time_);
}

namespace {
template <class T>
constexpr std::size_t kWidth = std::is_same_v<T, double> ? 1 : kW;
template <class T>
BLUNT_FORCE_INLINE T ldv(const AlignedVector<double>& a, std::size_t i) {
  if constexpr (std::is_same_v<T, double>)
    return a[i];
  else
    return T::load_unaligned(a.data() + i);
}
template <class T>
BLUNT_FORCE_INLINE void stv(AlignedVector<double>& a, std::size_t i, const T& v) {
  if constexpr (std::is_same_v<T, double>)
    a[i] = v;
  else
    v.store_unaligned(a.data() + i);
}
template <class T>
BLUNT_FORCE_INLINE void to_array(const T& v, double* out) {
  if constexpr (std::is_same_v<T, double>)
    out[0] = v;
  else
    v.store_unaligned(out);
}
// the records i .. i + width - 1 of rec (8 doubles each) from the fields f[0..7]
template <class T>
BLUNT_FORCE_INLINE void store_records(double* rec, std::size_t i, const T* f) {
  if constexpr (std::is_same_v<T, double>) {
    for (std::size_t k = 0; k < 8; ++k) rec[8 * i + k] = f[k];
  } else {
#if BLUNT_ENABLE_SIMD
    Fields8 r;
    for (std::size_t k = 0; k < 8; ++k) r.f[k] = f[k];
    store8(rec, i, r);
#endif
  }
}
}  // namespace

// ---- passes
// ---------------------------------------------------------------------------------------

template <SphKernel K>
void SphSystem::shepard_chunk(std::size_t c) {
  ParticleStore& p = ps_;
  const std::size_t b = c * opt_.chunk, e = std::min(b + opt_.chunk, p.size());
  const std::vector<std::int32_t>& ptr = nb_.ptr();
  const std::int32_t* idx = nb_.idx().data();
  for (std::size_t i = b; i < e; ++i) {
    if (kind_[i] == kImage) continue;
    const double hi = p.h[i];
    const double w0 = sph_kernel_fixed<K>(0.0, hi).w;  // the particle itself
    double num = p.mass[i] * w0, den = p.mass[i] / p.rho[i] * w0;
    for (std::int32_t k = ptr[i]; k < ptr[i + 1]; ++k) {
      const auto j = static_cast<std::size_t>(idx[k]);
      const double dx = p.x[i] - p.x[j], dy = p.y[i] - p.y[j], dz = p.z[i] - p.z[j];
      const double r2 = dx * dx + dy * dy + dz * dz;
      const double w = sph_kernel_fixed<K>(r2, 0.5 * (hi + p.h[j])).w;
      num += p.mass[j] * w;
      den += p.mass[j] / p.rho[j] * w;
    }
    rho_shep_[i] = num / den;
  }
}

template <SphKernel K, bool Uniform>
void SphSystem::rate_chunk(std::size_t c, double dt, bool shepard) {
  ParticleStore& p = ps_;
  const std::size_t b = c * opt_.chunk, e = std::min(b + opt_.chunk, p.size());
  ChunkResult& res = chunk_[c];
  res.bad_input = res.bad_result = -1;
  const std::vector<std::int32_t>& ptr = nb_.ptr();
  const std::int32_t* idx = nb_.idx().data();
  const double *px = p.x.data(), *py = p.y.data(), *pz = p.z.data();
  const double *pvx = p.vx.data(), *pvy = p.vy.data(), *pvz = p.vz.data();
  const double *pm = p.mass.data(), *ph = p.h.data();
  const double* reca = rec_a_.data();
  const bool corr = opt_.gradient_correction;
  const bool extrapolate = opt_.boundary_extrapolation;
  for (std::size_t i = b; i < e; ++i) {
    upd_[i] = 0;
    if (kind_[i] == kImage) continue;
    const double xi = px[i], yi = py[i], zi = pz[i], vxi = pvx[i], vyi = pvy[i], vzi = pvz[i];
    const double rho_old = p.rho[i], p_old = p.p[i], e_old = p.e[i];
    const Sym6<double> s_old{p.sxx[i], p.syy[i], p.szz[i], p.sxy[i], p.syz[i], p.szx[i]};
    int in_code = 0;
    if (!finite3(xi, yi, zi))
      in_code = kBadPosition;
    else if (!finite3(vxi, vyi, vzi))
      in_code = kBadVelocity;
    else if (!(rho_old > 0.0) || !std::isfinite(rho_old))
      in_code = kBadDensityIn;
    else if (!std::isfinite(p_old + e_old + s_old.xx + s_old.yy + s_old.zz + s_old.xy + s_old.yz +
                            s_old.zx))
      in_code = kBadStateIn;
    if (in_code != 0) {
      if (res.bad_input < 0) {
        res.bad_input = static_cast<std::int64_t>(i);
        res.input_code = in_code;
      }
      continue;
    }
    if (extrapolate && kind_[i] == kFixed) {  // boundary_chunk() updates it
      act_cnt_[i] = -1;                       // and the force pass takes its full list
      continue;
    }
    // pair sums over the list, one neighbour per lane; the pairs inside the support (dw_r < 0)
    // are kept for the force pass, which sees the same positions (the lists extend a skin
    // beyond the support: about a fifth of the pairs are outside it)
    // why 15 separate accumulators, not a SphRateSums<Lane>: the 960-byte struct stayed in
    // memory (its lanes stored and reloaded around the act list's masked store every group);
    // the sums are sph_rate_pair's (kernels/sph_physics.hpp), term by term in its order
    const Lane z(0.0);
    Lane n00 = z, n01 = z, n02 = z, n10 = z, n11 = z, n12 = z, n20 = z, n21 = z, n22 = z;
    Lane gxx = z, gyy = z, gzz = z, gxy = z, gyz = z, gzx = z;
    const Lane bx(xi), by(yi), bz(zi), bvx(vxi), bvy(vyi), bvz(vzi), bh(ph[i]), bm(pm[i]);
    std::uint8_t* act = act_mask_.data() + act_base(i);
    std::size_t n_act = 0;
    for_each_group(
        idx + ptr[i], static_cast<std::size_t>(ptr[i + 1] - ptr[i]), static_cast<std::int32_t>(i),
        [&](const Gather& g, const std::int32_t*, std::size_t valid)
            __attribute__((always_inline)) {
              using blunt::math::fma;
              const Fields8 ka = fetch8(reca, g);  // x y z vx vy vz m h
              const Vec3<Lane> xij{bx - ka.f[0], by - ka.f[1], bz - ka.f[2]};
              const Lane r2 = dot(xij, xij);
              Lane hij = bh, mj = bm;
              if constexpr (!Uniform) {
                hij = Lane(0.5) * (bh + ka.f[7]);
                mj = ka.f[6];
              }
              const SphKernelValue<Lane> kv = sph_kernel_fixed<K>(r2, hij);
              const Vec3<Lane> vij{bvx - ka.f[3], bvy - ka.f[4], bvz - ka.f[5]};
              const Lane a = -(mj * kv.dw_r);
              const Lane ax = a * xij.x, ay = a * xij.y, az = a * xij.z;
              n00 = fma(vij.x, ax, n00);
              n01 = fma(vij.x, ay, n01);
              n02 = fma(vij.x, az, n02);
              n10 = fma(vij.y, ax, n10);
              n11 = fma(vij.y, ay, n11);
              n12 = fma(vij.y, az, n12);
              n20 = fma(vij.z, ax, n20);
              n21 = fma(vij.z, ay, n21);
              n22 = fma(vij.z, az, n22);
              if (corr) {
                gxx = fma(xij.x, ax, gxx);
                gyy = fma(xij.y, ay, gyy);
                gzz = fma(xij.z, az, gzz);
                gxy = fma(xij.x, ay, gxy);
                gyz = fma(xij.y, az, gyz);
                gzx = fma(xij.z, ax, gzx);
              }
              const unsigned live = lane_mask(kv.dw_r < Lane(0.0)) & ((1u << valid) - 1u);
              *act++ = static_cast<std::uint8_t>(live);
              n_act += static_cast<std::size_t>(__builtin_popcount(live));
            });
    act_cnt_[i] = static_cast<std::int32_t>(n_act);
    // the sums for update_chunk() below (why not the update here: it runs in lanes there, 8
    // particles at a time; one by one it was 14 % of the SPH cycle, BM_SphCycle/26100/1)
    {  // (without the correction the Gamma accumulators stay zero: their sums are 0)
      const Lane v[16] = {n00, n01, n02, n10, n11, n12, n20, n21,
                          n22, gxx, gyy, gzz, gxy, gyz, gzx, z};
      alignas(64) double r[16];
      hsum8(v, r);
      hsum8(v + 8, r + 8);
      for (std::size_t k = 0; k < 15; ++k) rsum_[k][i] = r[k];
    }
    upd_[i] = 1;
  }
  update_chunk(b, e, dt, shepard, res);
}

void SphSystem::update_chunk(std::size_t b, std::size_t e, double dt, bool shepard,
                             ChunkResult& res) {
  const ParticleStore& p = ps_;
  const auto report = [&](std::size_t i, int code) {
    if (code != 0 && res.bad_result < 0) {
      res.bad_result = static_cast<std::int64_t>(i);
      res.result_code = code;
    }
  };
  const auto one = [&](std::size_t i) {
    SphRateSums<double> s;
    for (int a = 0; a < 3; ++a)
      for (int c = 0; c < 3; ++c) s.n.a[a][c] = rsum_[static_cast<std::size_t>(3 * a + c)][i];
    s.gamma = {rsum_[9][i], rsum_[10][i], rsum_[11][i], rsum_[12][i], rsum_[13][i], rsum_[14][i]};
    report(i, update_particle(i, s, dt, shepard ? rho_shep_[i] : p.rho[i], nullptr));
  };
  std::size_t i = b;
#if BLUNT_ENABLE_SIMD
  // a batch in lanes where all its particles take the update and share one material (the
  // material's equation of state is then one branch); else one by one
  for (; i + kW <= e; i += kW) {
    bool lanes = true;
    for (std::size_t l = 0; l < kW; ++l)
      lanes = lanes && upd_[i + l] != 0 && p.material[i + l] == p.material[i];
    if (lanes) {
      Mat3<Lane> n;
      for (int a = 0; a < 3; ++a)
        for (int c = 0; c < 3; ++c)
          n.a[a][c] = ldv<Lane>(rsum_[static_cast<std::size_t>(3 * a + c)], i);
      const Sym6<Lane> gamma{ldv<Lane>(rsum_[9], i),  ldv<Lane>(rsum_[10], i),
                             ldv<Lane>(rsum_[11], i), ldv<Lane>(rsum_[12], i),
                             ldv<Lane>(rsum_[13], i), ldv<Lane>(rsum_[14], i)};
      int code[kW];
      update_t<Lane>(i, n, gamma, dt, ldv<Lane>(shepard ? rho_shep_ : p.rho, i), nullptr, code);
      for (std::size_t l = 0; l < kW; ++l) report(i + l, code[l]);
    } else {
      for (std::size_t l = 0; l < kW; ++l)
        if (upd_[i + l] != 0) one(i + l);
    }
  }
#endif
  for (; i < e; ++i)
    if (upd_[i] != 0) one(i);
}

// ---- the particle update, one particle (T = double) or kW of one material (T = Lane) --------


// c, records b and r, P_zz of the particles [i, i + width) from their rho, p, s and C. In lanes
// the artificial stress is the branch-free form (kernels/sph_physics.hpp: the same bits for a
// definite stress, round-off of the lanes' acos otherwise).
template <class T>
void SphSystem::derived_t(std::size_t i) {
  ParticleStore& p = ps_;
  const SphMaterialConst& mc = mconst_[static_cast<std::size_t>(p.material[i])];
  const Sym6<T> s{ldv<T>(p.sxx, i), ldv<T>(p.syy, i), ldv<T>(p.szz, i),
                  ldv<T>(p.sxy, i), ldv<T>(p.syz, i), ldv<T>(p.szx, i)};
  const T rho = ldv<T>(p.rho, i), pr = ldv<T>(p.p, i);
  const Sym6<T> sr = sigma_over_rho2(s, pr, rho);
  const T cs = sph_sound_speed(mc, rho, ldv<T>(p.rho0, i));
  stv(c_, i, cs);
  T rb[8], rr[8];
  if (opt_.gradient_correction) {
    const Sym6<T> c{ldv<T>(corr_[0], i), ldv<T>(corr_[1], i), ldv<T>(corr_[2], i),
                    ldv<T>(corr_[3], i), ldv<T>(corr_[4], i), ldv<T>(corr_[5], i)};
    const Mat3<T> pk = sym_mul_sym(sr, c);
    for (int k = 0; k < 3; ++k) {
      rb[k] = pk.a[0][k];
      rb[3 + k] = pk.a[1][k];
    }
    rb[6] = pk.a[2][0];
    rb[7] = pk.a[2][1];
    stv(p22_, i, pk.a[2][2]);
    rr[6] = rho;
    rr[7] = cs;
  } else {
    rb[0] = rho;
    rb[1] = cs;
    store_sym(sr, rb + 2);
  }
  store_records(rec_b_.data(), i, rb);
  if (rec_r_.empty()) return;
  Sym6<T> r{T(0.0), T(0.0), T(0.0), T(0.0), T(0.0), T(0.0)};
  if (opt_.artificial_stress) {
    const Sym6<T> sig{s.xx - pr, s.yy - pr, s.zz - pr, s.xy, s.yz, s.zx};
    if constexpr (std::is_same_v<T, double>)
      r = sph_artificial_stress(sig, rho, opt_.art_eps);
    else
      r = sph_artificial_stress_lanes(sig, rho, opt_.art_eps);
  }
  store_sym(r, rr);
  if (!opt_.gradient_correction) {  // (rec_r_ exists: artificial stress on)
    rr[6] = ldv<T>(inv_wref_, i);
    rr[7] = T(0.0);
  }
  store_records(rec_r_.data(), i, rr);
}

// The particles [i, i + width) from their pair sums n (N) and gamma (Gamma): density, C, stress,
// pressure, energy, then derived_t(); code[l]: 0, kBadDensity or kBadState. given (one particle
// only): the boundary extrapolation's density and stress instead of the integrated ones. In
// lanes the operations are those of one particle, in its order: the same bits, except where a
// lane calls a library function (acos, kernels/sph_physics.hpp; pow of the Tait equation of
// state).
template <class T>
void SphSystem::update_t(std::size_t i, const Mat3<T>& n, const Sym6<T>& gamma, double dt,
                         const T& rho_base, const BoundaryState* given, int* code) {
  // the particle alone reads and writes its rho, p, s, e in the pass that calls this
  ParticleStore& p = ps_;
  const T rho_old = ldv<T>(p.rho, i), p_old = ldv<T>(p.p, i), e_old = ldv<T>(p.e, i);
  const Sym6<T> s_old{ldv<T>(p.sxx, i), ldv<T>(p.syy, i), ldv<T>(p.szz, i),
                      ldv<T>(p.sxy, i), ldv<T>(p.syz, i), ldv<T>(p.szx, i)};
  const SphMaterialConst& mc = mconst_[static_cast<std::size_t>(p.material[i])];
  const T tdt(dt);
  const T drho = -(n.a[0][0] + n.a[1][1] + n.a[2][2]);
  T rho_new = rho_base + tdt * drho;
  if constexpr (std::is_same_v<T, double>)
    if (given) rho_new = given->rho;
  Sym6<T> c{T(1.0), T(1.0), T(1.0), T(0.0), T(0.0), T(0.0)};
  if (opt_.gradient_correction) {
    c = sph_correction(gamma, rho_new);
    stv(corr_[0], i, c.xx);
    stv(corr_[1], i, c.yy);
    stv(corr_[2], i, c.zz);
    stv(corr_[3], i, c.xy);
    stv(corr_[4], i, c.yz);
    stv(corr_[5], i, c.zx);
  }
  Sym6<T> s_new{T(0.0), T(0.0), T(0.0), T(0.0), T(0.0), T(0.0)};
  if (mc.shear > 0.0) {
    bool from_given = false;
    if constexpr (std::is_same_v<T, double>) {
      if (given) {
        s_new = deviator(given->s);
        from_given = true;
      }
    }
    if (!from_given)
      s_new = sph_stress_update(s_old, sph_velocity_gradient(n, c, rho_new), T(mc.shear), tdt);
  }
  const T p_new = sph_pressure(mc, rho_new, ldv<T>(p.rho0, i));
  const Sym6<T> sr_old = sigma_over_rho2(s_old, p_old, rho_old);
  const Sym6<T> sr_new = sigma_over_rho2(s_new, p_new, rho_new);
  // (sr_{n-1} + sr_n)/2 : N C  (P : N with P = sr C, kernels/sph_physics.hpp; C of this cycle
  // for both ends: the correction changes with the neighbourhood only, slowly)
  const Sym6<T> nc = opt_.gradient_correction ? sym(mul_sym(n, c)) : sym(n);
  const T de = ddot(T(0.5) * (sr_old + sr_new), nc);
  const T e_new = e_old + tdt * de;
  stv(p.drho, i, drho);
  stv(p.rho, i, rho_new);
  stv(p.p, i, p_new);
  stv(p.sxx, i, s_new.xx);
  stv(p.syy, i, s_new.yy);
  stv(p.szz, i, s_new.zz);
  stv(p.sxy, i, s_new.xy);
  stv(p.syz, i, s_new.yz);
  stv(p.szx, i, s_new.zx);
  stv(p.e, i, e_new);
  stv(p.de, i, de);
  constexpr std::size_t w = kWidth<T>;
  double r[w], q[w];
  to_array(rho_new, r);
  to_array(p_new + e_new + s_new.xx + s_new.yy + s_new.zz + s_new.xy + s_new.yz + s_new.zx, q);
  bool ok = true;
  for (std::size_t l = 0; l < w; ++l) {
    code[l] = !(r[l] > 0.0) || !std::isfinite(r[l]) ? kBadDensity
              : !std::isfinite(q[l])                 ? kBadState
                                                     : 0;
    ok = ok && code[l] == 0;
  }
  // (a failed particle stops the run after this pass: its records do not matter then)
  if (ok || w > 1) derived_t<T>(i);
}

int SphSystem::update_particle(std::size_t i, const SphRateSums<double>& s, double dt,
                               double rho_base, const BoundaryState* given) {
  int code = 0;
  update_t<double>(i, s.n, s.gamma, dt, rho_base, given, &code);
  return code;
}

template <SphKernel K>
void SphSystem::boundary_chunk(std::size_t c, double dt) {
  ParticleStore& p = ps_;
  const std::size_t b = c * opt_.chunk, e = std::min(b + opt_.chunk, fixed_.size());
  ChunkResult& res = chunk_[c];
  res.bad_result = -1;
  const std::vector<std::int32_t>& ptr = nb_.ptr();
  const std::int32_t* idx = nb_.idx().data();
  const bool corr = opt_.gradient_correction;
  for (std::size_t f = b; f < e; ++f) {
    const auto i = static_cast<std::size_t>(fixed_[f]);
    SphRateSums<double> s = sph_rate_zero<double>();
    double sw = 0.0, srho = 0.0;
    Sym6<double> ss{0, 0, 0, 0, 0, 0};
    for (std::int32_t k = ptr[i]; k < ptr[i + 1]; ++k) {
      const auto j = static_cast<std::size_t>(idx[k]);
      const Vec3<double> xij{p.x[i] - p.x[j], p.y[i] - p.y[j], p.z[i] - p.z[j]};
      const SphKernelValue<double> kv = sph_kernel_fixed<K>(dot(xij, xij), 0.5 * (p.h[i] + p.h[j]));
      const Vec3<double> vij{p.vx[i] - p.vx[j], p.vy[i] - p.vy[j], p.vz[i] - p.vz[j]};
      sph_rate_pair(s, xij, vij, p.mass[j], kv.dw_r, corr);
      if (free_like_[j]) {  // Shepard weights over the free neighbours (and their images)
        sw += kv.w;
        srho += kv.w * p.rho[j];
        ss = ss + kv.w * Sym6<double>{p.sxx[j], p.syy[j], p.szz[j], p.sxy[j], p.syz[j], p.szx[j]};
      }
    }
    int code;
    if (sw > 0.0) {
      const double iw = 1.0 / sw;
      const BoundaryState given{srho * iw, iw * ss};
      code = update_particle(i, s, dt, p.rho[i], &given);
    } else {  // no free neighbour: deep in the wall, its own evolution
      code = update_particle(i, s, dt, p.rho[i], nullptr);
    }
    if (code != 0 && res.bad_result < 0) {
      res.bad_result = static_cast<std::int64_t>(i);
      res.result_code = code;
    }
  }
}

template <SphKernel K, bool Uniform, bool Corr, bool Art>
void SphSystem::force_chunk(std::size_t c, double dt) {
  ParticleStore& p = ps_;
  const std::size_t b = c * opt_.chunk, e = std::min(b + opt_.chunk, p.size());
  ChunkResult& res = chunk_[c];
  res.bad_result = -1;
  res.dt_min = std::numeric_limits<double>::infinity();
  res.dt_arg = -1;
  const std::vector<std::int32_t>& ptr = nb_.ptr();
  const std::int32_t* idx = nb_.idx().data();
  const double *pm = p.mass.data(), *ph = p.h.data(), *pc = c_.data();
  const double* reca = rec_a_.data();
  const double* recb = rec_b_.data();
  const double* recr = rec_r_.data();
  const double* p22 = Corr ? p22_.data() : nullptr;
  const double* iwr = inv_wref_.data();
  constexpr bool art = Art;
  const int art_n = opt_.art_n;
  const SphPairConst pcst = pair_;
  constexpr double kSkip = std::numeric_limits<double>::quiet_NaN();  // no time step
  // the live pairs of particle i + 1 are compacted from its list and masks while particle i's
  // are used (why: compacted just before use, the loads of the first groups waited for the
  // compaction's unaligned stores, which they straddle; a register-only compaction put a chain
  // of dependent shuffles before every particle: both cost more than the masks saved). Two
  // buffers per thread, grown once to the longest list.
  static thread_local std::vector<std::int32_t> cbuf[2];
  const auto compact_of = [&](std::size_t j, std::vector<std::int32_t>& out) -> std::size_t {
    if (j >= e || kind_[j] == kImage || act_cnt_[j] < 0) return 0;
    const auto len = static_cast<std::size_t>(ptr[j + 1] - ptr[j]);
    if (out.size() < len + kW) out.resize(2 * (len + kW));
    return compact_live(idx + ptr[j], len, act_mask_.data() + act_base(j), out.data());
  };
  std::size_t n_next = compact_of(b, cbuf[0]);
  for (std::size_t i = b; i < e; ++i) {
    const std::size_t n_cur = n_next;
    const std::int32_t* cur = cbuf[(i - b) & 1].data();
    n_next = compact_of(i + 1, cbuf[(i + 1 - b) & 1]);
    if (kind_[i] == kImage) {
      p.fx[i] = p.fy[i] = p.fz[i] = 0.0;
      dt_mu_[i] = kSkip;
      continue;
    }
    // particle i: its records broadcast to the lanes
    const double* ra = reca + 8 * i;
    const double* rb = recb + 8 * i;
    const double* rr_i = Corr || Art ? recr + 8 * i : nullptr;
    const Lane bx(ra[0]), by(ra[1]), bz(ra[2]), bvx(ra[3]), bvy(ra[4]), bvz(ra[5]);
    const Lane bm(ra[6]), bh(ra[7]);
    const Lane brho(Corr ? rr_i[6] : rb[0]), bc(Corr ? rr_i[7] : rb[1]);
    // why P_i (or sr_i) and R_i are not in the loop: their terms sum_j a_j P_i x_ij =
    // P_i sum_j a_j x_ij (a_j = m_j dw_r, and a_j f^n for R_i) are applied once per particle
    // from 6 accumulators, instead of 15 additions per group and 15 registers held by them
    const Lane z(0.0);
    Lane sax = z, say = z, saz = z, sfx = z, sfy = z, sfz = z;
    const Lane biw(Art ? iwr[i] : 0.0);  // 1 / W(dp, h_i)
    SphForceSums<Lane> acc = sph_force_zero<Lane>();
    // the artificial stress power (R_{n-1} + R_n)/2 : F_i with F_i = sum_j m_j f^n v_ji (x)
    // grad_i W_ij, summed per pair as -m_j f^n dw_r v_ij . (R_mid x_ij): one accumulator
    // instead of the 9 of F_i (R_mid is known before the loop: R_n came from the rate pass)
    Sym6<Lane> bq{Lane(0.0), Lane(0.0), Lane(0.0), Lane(0.0), Lane(0.0), Lane(0.0)};
    if constexpr (Art)
      bq = {Lane(0.5 * (rs_prev_[0][i] + rr_i[0])), Lane(0.5 * (rs_prev_[1][i] + rr_i[1])),
            Lane(0.5 * (rs_prev_[2][i] + rr_i[2])), Lane(0.5 * (rs_prev_[3][i] + rr_i[3])),
            Lane(0.5 * (rs_prev_[4][i] + rr_i[4])), Lane(0.5 * (rs_prev_[5][i] + rr_i[5]))};
    Lane hart(0.0);
    // the pairs inside the support found by the rate pass, or the full list (fixed particles
    // updated by boundary_chunk())
    const auto pair_body = [&](const Gather& g, const std::int32_t*, std::size_t)
                               __attribute__((always_inline)) {
          const Fields8 ka = fetch8(reca, g);  // x y z vx vy vz m h of the neighbours
          const Fields8 st = fetch8(recb, g);  // rho c sr, or P (8 of 9)
          const Vec3<Lane> xij{bx - ka.f[0], by - ka.f[1], bz - ka.f[2]};
          const Lane r2 = dot(xij, xij);
          Lane hij = bh, mj = bm;
          if constexpr (!Uniform) {
            hij = Lane(0.5) * (bh + ka.f[7]);
            mj = ka.f[6];
          }
          const Vec3<Lane> vij{bvx - ka.f[3], bvy - ka.f[4], bvz - ka.f[5]};
          Vec3<Lane> sx;  // sr_j x_ij, or P_j x_ij (the i half after the loop)
          Lane c_sum, rho_sum;  // c_i + c_j, rho_i + rho_j
          Fields8 rr;  // R_j, and rho_j c_j with the correction
          if constexpr (Corr || Art) rr = fetch8(recr, g);
          if constexpr (Corr) {
            Mat3<Lane> pj;
            for (int k = 0; k < 3; ++k) {
              pj.a[0][k] = st.f[k];
              pj.a[1][k] = st.f[3 + k];
            }
            pj.a[2][0] = st.f[6];
            pj.a[2][1] = st.f[7];
            pj.a[2][2] = g(p22);
            sx = mul(pj, xij);
            c_sum = bc + rr.f[7];
            rho_sum = brho + rr.f[6];
          } else {
            const Sym6<Lane> sr_j{st.f[2], st.f[3], st.f[4], st.f[5], st.f[6], st.f[7]};
            sx = mul(sr_j, xij);
            c_sum = bc + st.f[1];
            rho_sum = brho + st.f[0];
          }
          const SphKernelValue<Lane> kv = sph_kernel_fixed<K>(r2, hij);
          const Lane am = mj * kv.dw_r;
          Lane af(0.0);  // am f^n
          Sym6<Lane> r_sum{Lane(0.0), Lane(0.0), Lane(0.0), Lane(0.0), Lane(0.0), Lane(0.0)};
          Lane fn(0.0);
          if constexpr (Art) {
            r_sum = {rr.f[0], rr.f[1], rr.f[2], rr.f[3], rr.f[4], rr.f[5]};  // R_j
            Lane iw = biw;  // 1 / W(dp, h): uniform h, m and rho0 give one value
            if constexpr (!Uniform) iw = Lane(0.5) * (biw + (Corr ? g(iwr) : rr.f[6]));
            if (art_n == 4) {  // why: the default; two multiplications, not a chain of three
              const Lane f = kv.w * iw;
              const Lane f2 = f * f;
              fn = f2 * f2;
            } else {
              fn = sph_tensile_factor(kv.w, iw, art_n);
            }
            using blunt::math::fma;
            af = am * fn;
            hart = fma(af, dot(vij, mul(bq, xij)), hart);
          }
          sph_force_pair(acc, xij, r2, vij, hij, kv.dw_r, mj, sx, c_sum, rho_sum, pcst, art, r_sum,
                         fn);
          {
            using blunt::math::fma;
            sax = fma(am, xij.x, sax);
            say = fma(am, xij.y, say);
            saz = fma(am, xij.z, saz);
            if constexpr (Art) {
              sfx = fma(af, xij.x, sfx);
              sfy = fma(af, xij.y, sfy);
              sfz = fma(af, xij.z, sfz);
            }
          }
    };
    const auto len = static_cast<std::size_t>(ptr[i + 1] - ptr[i]);
    if (act_cnt_[i] < 0)
      for_each_group(idx + ptr[i], len, static_cast<std::int32_t>(i), pair_body);
    else
      for_each_group(cur, n_cur, static_cast<std::int32_t>(i), pair_body);
    alignas(64) double red[8];
    {
      const Lane v[8] = {acc.acc.x, acc.acc.y, acc.acc.z, sax, say, saz, acc.heat, hart};
      hsum8(v, red);
    }
    double ax = red[0], ay = red[1], az = red[2];
    {  // the i halves: P_i (or sr_i) sum_j a_j x_ij, R_i sum_j a_j f^n x_ij
      const Vec3<double> sa{red[3], red[4], red[5]};
      Vec3<double> ti;
      if constexpr (Corr) {
        Mat3<double> pi_;
        for (int k = 0; k < 3; ++k) {
          pi_.a[0][k] = rb[k];
          pi_.a[1][k] = rb[3 + k];
        }
        pi_.a[2][0] = rb[6];
        pi_.a[2][1] = rb[7];
        pi_.a[2][2] = p22[i];
        ti = mul(pi_, sa);
      } else {
        ti = mul(Sym6<double>{rb[2], rb[3], rb[4], rb[5], rb[6], rb[7]}, sa);
      }
      if constexpr (Art) {
        const Vec3<double> sf{hsum(sfx), hsum(sfy), hsum(sfz)};
        ti = ti + mul(Sym6<double>{rr_i[0], rr_i[1], rr_i[2], rr_i[3], rr_i[4], rr_i[5]}, sf);
      }
      ax += ti.x;
      ay += ti.y;
      az += ti.z;
    }
    double heat = -0.5 * red[6];
    if constexpr (Art) {  // (R_{n-1} + R_n)/2 : F_i, and R_n kept for the next cycle
      heat -= red[7];
      const double* rn = recr + 8 * i;
      for (std::size_t k = 0; k < 6; ++k) rs_prev_[k][i] = rn[k];
    }
    const double mu_max = hmax(acc.mu_max);
    const double m = pm[i];
    p.fx[i] = m * ax;
    p.fy[i] = m * ay;
    p.fz[i] = m * az;
    p.e[i] += dt * heat;
    p.de[i] += heat;
    if (!finite3(p.fx[i], p.fy[i], p.fz[i]) || !std::isfinite(p.e[i])) {
      if (res.bad_result < 0) {
        res.bad_result = static_cast<std::int64_t>(i);
        res.result_code = kBadForce;
      }
      dt_mu_[i] = kSkip;
      continue;
    }
    dt_mu_[i] = mu_max;
    dt_a2_[i] = kind_[i] == kFree ? ax * ax + ay * ay + az * az : 0.0;
  }
  // the time steps of the chunk's particles, in lanes (why: the square roots and divisions of
  // one particle at a time were 4 % of the force pass); the first smallest in particle order
  std::size_t i = b;
#if BLUNT_ENABLE_SIMD
  for (; i + kW <= e; i += kW) {
    const Lane dti = sph_time_step(Lane::load_unaligned(ph + i), Lane::load_unaligned(pc + i),
                                   Lane::load_unaligned(dt_mu_.data() + i),
                                   xsimd::sqrt(Lane::load_unaligned(dt_a2_.data() + i)), pcst,
                                   opt_.cfl, opt_.force_dt);
    alignas(64) double d[kW];
    dti.store_aligned(d);
    for (std::size_t l = 0; l < kW; ++l)
      if (d[l] < res.dt_min) {  // (a skipped particle's NaN never is)
        res.dt_min = d[l];
        res.dt_arg = static_cast<std::int64_t>(i + l);
      }
  }
#endif
  for (; i < e; ++i) {
    const double dti = sph_time_step(ph[i], pc[i], dt_mu_[i], std::sqrt(dt_a2_[i]), pcst,
                                     opt_.cfl, opt_.force_dt);
    if (dti < res.dt_min) {
      res.dt_min = dti;
      res.dt_arg = static_cast<std::int64_t>(i);
    }
  }
}

// ---- the cycle
// ------------------------------------------------------------------------------------

void SphSystem::compute_forces(Executor& ex, double dt_prev, std::int64_t cycle, double time) {
  if (!initialized_) throw std::logic_error("SphSystem::compute_forces before initialize()");
  cycle_ = cycle;
  time_ = time;
  // subcycling: between evaluations the particles take the internal forces extrapolated from
  // the last two (why and the rule: SphOptions::subcycles)
  if (opt_.subcycles > 1) {
    sub_time_ += dt_prev;
    // (held_ is empty after a restart from a run that evaluated every cycle: evaluate now)
    if (cycles_run_ > 0 && held_[0].size() == ps_.size() && sub_count_ + 1 < opt_.subcycles &&
        sub_time_ + dt_prev <= dt_stable_) {
      ++sub_count_;
      // linear in time through the last two evaluations (F_k + (t - t_k) / (t_k - t_(k-1))
      // (F_k - F_(k-1))), where both are of the same store order; else held (slope 0 on F_k
      // itself, exactly F_k)
      const double slope = sub_slope_ ? sub_time_ / sub_interval_ : 0.0;
      const std::array<AlignedVector<double>, 3>& base = sub_slope_ ? prev_held_ : held_;
      ex.run(ex.pass_id("sph.hold"), num_chunks(), [this, slope, &base](std::size_t c) {
        ParticleStore& p = ps_;
        const std::size_t b = c * opt_.chunk, e = std::min(b + opt_.chunk, p.size());
        for (std::size_t i = b; i < e; ++i) {
          p.fx[i] = held_[0][i] + slope * (held_[0][i] - base[0][i]);
          p.fy[i] = held_[1][i] + slope * (held_[1][i] - base[1][i]);
          p.fz[i] = held_[2][i] + slope * (held_[2][i] - base[2][i]);
        }
      });
      return;
    }
    dt_prev = sub_time_;  // the evaluation integrates over the time since the last one
    sub_interval_ = sub_time_;
    sub_perm_ = permutations_;
    sub_time_ = 0.0;
    sub_count_ = 0;
  }
  update_neighbours(ex);
  const std::size_t nc = num_chunks();
  // the kinematic records x_n, v_{n-1/2}, m, h (each chunk its own particles)
  ex.run(ex.pass_id("sph.pack"), nc, [this](std::size_t c) {
    const ParticleStore& p = ps_;
    const std::size_t b = c * opt_.chunk, e = std::min(b + opt_.chunk, p.size());
    for (std::size_t i = b; i < e; ++i) {
      double* r = rec_a_.data() + 8 * i;
      r[0] = p.x[i];
      r[1] = p.y[i];
      r[2] = p.z[i];
      r[3] = p.vx[i];
      r[4] = p.vy[i];
      r[5] = p.vz[i];
      r[6] = p.mass[i];
      r[7] = p.h[i];
    }
  });
  const bool shepard =
      opt_.shepard_interval > 0 && cycles_run_ > 0 && cycles_run_ % opt_.shepard_interval == 0;
  cur_dt_ = dt_prev;
  cur_shepard_ = shepard;
  // (the task bodies capture only `this`: a std::function of one pointer does not allocate)
  const bool wendland = opt_.kernel == SphKernel::WendlandC2;
  if (shepard) {
    if (wendland)
      ex.run(ex.pass_id("sph.shepard"), nc,
             [this](std::size_t c) { shepard_chunk<SphKernel::WendlandC2>(c); });
    else
      ex.run(ex.pass_id("sph.shepard"), nc,
             [this](std::size_t c) { shepard_chunk<SphKernel::CubicSpline>(c); });
  }
  const int pass_rate = ex.pass_id("sph.rate");
  if (wendland && uniform_)
    ex.run(pass_rate, nc, [this](std::size_t c) {
      rate_chunk<SphKernel::WendlandC2, true>(c, cur_dt_, cur_shepard_);
    });
  else if (wendland)
    ex.run(pass_rate, nc, [this](std::size_t c) {
      rate_chunk<SphKernel::WendlandC2, false>(c, cur_dt_, cur_shepard_);
    });
  else if (uniform_)
    ex.run(pass_rate, nc, [this](std::size_t c) {
      rate_chunk<SphKernel::CubicSpline, true>(c, cur_dt_, cur_shepard_);
    });
  else
    ex.run(pass_rate, nc, [this](std::size_t c) {
      rate_chunk<SphKernel::CubicSpline, false>(c, cur_dt_, cur_shepard_);
    });
  // the first bad particle by own input, else by result, in particle order
  for (const ChunkResult& r : chunk_)
    if (r.bad_input >= 0) fail(static_cast<std::size_t>(r.bad_input), r.input_code);
  for (const ChunkResult& r : chunk_)
    if (r.bad_result >= 0) fail(static_cast<std::size_t>(r.bad_result), r.result_code);
  sync_image_state();
  if (opt_.boundary_extrapolation && !fixed_.empty()) {
    // the fixed particles read their free neighbours' new state (and the images')
    const std::size_t nf = (fixed_.size() + opt_.chunk - 1) / opt_.chunk;
    if (wendland)
      ex.run(ex.pass_id("sph.boundary"), nf,
             [this](std::size_t c) { boundary_chunk<SphKernel::WendlandC2>(c, cur_dt_); });
    else
      ex.run(ex.pass_id("sph.boundary"), nf,
             [this](std::size_t c) { boundary_chunk<SphKernel::CubicSpline>(c, cur_dt_); });
    for (std::size_t c = 0; c < nf; ++c)
      if (chunk_[c].bad_result >= 0)
        fail(static_cast<std::size_t>(chunk_[c].bad_result), chunk_[c].result_code);
    sync_image_state();
  }

  // (the bodies are built once per system and capture only `this`: no allocation per cycle)
  const std::size_t which = (wendland ? 8u : 0u) + (uniform_ ? 4u : 0u) +
                            (opt_.gradient_correction ? 2u : 0u) +
                            (opt_.artificial_stress ? 1u : 0u);
  ex.run(ex.pass_id("sph.force"), nc, force_bodies_[which]);
  dt_stable_ = std::numeric_limits<double>::infinity();
  dt_particle_ = -1;
  for (const ChunkResult& r : chunk_) {  // why: in chunk order (min is exact anyway)
    if (r.bad_result >= 0) fail(static_cast<std::size_t>(r.bad_result), r.result_code);
    if (r.dt_min < dt_stable_) {
      dt_stable_ = r.dt_min;
      dt_particle_ = r.dt_arg;
    }
  }
  ++cycles_run_;
  if (opt_.subcycles > 1) {
    // the previous evaluation's forces, for the extrapolation, where the store kept its order
    // (a cell sort at this evaluation's rebuild permutes it: then held until the next one)
    sub_slope_ = held_[0].size() == ps_.size() && permutations_ == sub_perm_ &&
                 sub_interval_ > 0.0;
    if (sub_slope_) prev_held_.swap(held_);
    for (auto& a : held_) a.resize(ps_.size());
    ex.run(ex.pass_id("sph.hold"), nc, [this](std::size_t c) {
      const ParticleStore& p = ps_;
      const std::size_t b = c * opt_.chunk, e = std::min(b + opt_.chunk, p.size());
      for (std::size_t i = b; i < e; ++i) {
        held_[0][i] = p.fx[i];
        held_[1][i] = p.fy[i];
        held_[2][i] = p.fz[i];
      }
    });
  }
}

void SphSystem::integrate(Executor& ex, double dt_prev, double dt_next) {
  if (!initialized_) throw std::logic_error("SphSystem::integrate before initialize()");
  cur_dt_ = dt_prev;
  cur_dt_next_ = dt_next;
  ex.run(ex.pass_id("sph.integrate"), num_chunks(), [this](std::size_t c) {
    ParticleStore& p = ps_;
    const std::size_t b = c * opt_.chunk, e = std::min(b + opt_.chunk, p.size());
    const double dtp = cur_dt_, dtn = cur_dt_next_;
    const double dt_mid = 0.5 * (dtp + dtn);
    const double inv_dt_mid = dt_mid > 0.0 ? 1.0 / dt_mid : 0.0;
    ChunkResult& r = chunk_[c];
    r.bad_result = -1;
    double ke = 0.0, wb = 0.0, wa = 0.0;
    for (std::size_t i = b; i < e; ++i) {
      if (kind_[i] == kImage) continue;
      const double m = p.mass[i];
      const double v0[3] = {p.vx[i], p.vy[i], p.vz[i]};
      double v1[3];
      if (kind_[i] == kFree) {
        const double k = dt_mid / m;
        v1[0] = v0[0] + k * p.fx[i];
        v1[1] = v0[1] + k * p.fy[i];
        v1[2] = v0[2] + k * p.fz[i];
      } else {  // fixed: prescribed velocity; the reaction keeps it there
        const auto& vp = materials_[static_cast<std::size_t>(p.material[i])].velocity;
        const double f[3] = {p.fx[i], p.fy[i], p.fz[i]};
        double rf[3];
        for (int d = 0; d < 3; ++d) {
          v1[d] = vp[static_cast<std::size_t>(d)];
          rf[d] = m * (v1[d] - v0[d]) * inv_dt_mid - f[d];
        }
        wb += 0.5 * dtp * (rf[0] * v0[0] + rf[1] * v0[1] + rf[2] * v0[2]);
        wa += 0.5 * dtn * (rf[0] * v1[0] + rf[1] * v1[1] + rf[2] * v1[2]);
      }
      if (!finite3(v1[0], v1[1], v1[2])) {
        if (r.bad_result < 0) {
          r.bad_result = static_cast<std::int64_t>(i);
          r.result_code = kBadNewVelocity;
        }
        continue;
      }
      ke += 0.25 * m *
            (v0[0] * v0[0] + v0[1] * v0[1] + v0[2] * v0[2] + v1[0] * v1[0] + v1[1] * v1[1] +
             v1[2] * v1[2]);
      p.vx[i] = v1[0];
      p.vy[i] = v1[1];
      p.vz[i] = v1[2];
      p.x[i] += dtn * v1[0];
      p.y[i] += dtn * v1[1];
      p.z[i] += dtn * v1[2];
    }
    r.ke = ke;
    r.wb = wb;
    r.wa = wa;
  });
  double ke = 0.0, wb = 0.0, wa = 0.0;
  for (const ChunkResult& r : chunk_) {  // why: fixed-order sums
    if (r.bad_result >= 0) fail(static_cast<std::size_t>(r.bad_result), r.result_code);
    ke += r.ke;
    wb += r.wb;
    wa += r.wa;
  }
  kinetic_n_ = ke;
  w_n_ = w_acc_ + wb;
  w_acc_ += wb + wa;
  sync_image_motion();
}

SphDiagnostics SphSystem::diagnostics(Executor& ex) {
  ex.run(ex.pass_id("sph.energy"), num_chunks(), [this](std::size_t c) {
    const ParticleStore& p = ps_;
    const std::size_t b = c * opt_.chunk, e = std::min(b + opt_.chunk, p.size());
    ChunkResult& r = chunk_[c];
    double ei = 0.0, cnt = 0.0;
    double rmin = std::numeric_limits<double>::infinity(), rmax = -rmin, pmin = rmin, pmax = -rmin;
    for (std::size_t i = b; i < e; ++i) {
      if (kind_[i] == kImage) continue;
      ei += p.mass[i] * p.e[i];
      cnt += 1.0;
      rmin = std::min(rmin, p.rho[i]);
      rmax = std::max(rmax, p.rho[i]);
      pmin = std::min(pmin, p.p[i]);
      pmax = std::max(pmax, p.p[i]);
    }
    r.ei = ei;
    r.count = cnt;
    r.rho_min = rmin;
    r.rho_max = rmax;
    r.p_min = pmin;
    r.p_max = pmax;
  });
  SphDiagnostics d;
  d.kinetic = kinetic_n_;
  d.boundary_work = w_n_;
  double cnt = 0.0;
  d.rho_min = d.p_min = std::numeric_limits<double>::infinity();
  d.rho_max = d.p_max = -d.rho_min;
  for (const ChunkResult& r : chunk_) {  // why: fixed-order sums
    d.internal += r.ei;
    cnt += r.count;
    d.rho_min = std::min(d.rho_min, r.rho_min);
    d.rho_max = std::max(d.rho_max, r.rho_max);
    d.p_min = std::min(d.p_min, r.p_min);
    d.p_max = std::max(d.p_max, r.p_max);
  }
  d.num_particles = static_cast<std::size_t>(cnt);
  if (d.num_particles == 0) d.rho_min = d.rho_max = d.p_min = d.p_max = 0.0;
  return d;
}

}  // namespace blunt
