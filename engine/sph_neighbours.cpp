#include "engine/sph_neighbours.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

#if BLUNT_ENABLE_SIMD && defined(__AVX512F__) && defined(__AVX512VL__)
#include <immintrin.h>
#define BLUNT_NBR_AVX512 1
#endif

namespace blunt {

namespace {

// More cells than this along one axis means a particle has left the model (with a 3 mm search
// radius: 3 km); it also keeps the 64-bit cell keys and the cell count (3 x 20 bits) from
// overflowing.
constexpr double kMaxCellsPerAxis = 1048576.0;  // 2^20
std::string particle_name(const ParticleStore& ps, std::size_t i) {
  std::ostringstream s;
  s << "particle " << i;
  if (i < ps.ext_id.size()) s << " (id " << ps.ext_id[i] << ")";
  return s.str();
}

}  // namespace

SphNeighbours::SphNeighbours(const NeighbourParams& params) : params_(params) {
  if (!(params.support_factor > 0.0) || !std::isfinite(params.support_factor) ||
      !(params.skin >= 0.0) || !std::isfinite(params.skin) || !std::isfinite(params.cell_size) ||
      params.chunk < 1)
    throw std::invalid_argument(
        "SphNeighbours: support_factor must be > 0, skin >= 0, cell_size finite, chunk >= 1");
}

void SphNeighbours::bin(const ParticleStore& ps) {
  const std::size_t n = ps.size();
  sorted_.resize(n);
  key_.resize(n);
  cell_ix_.resize(3 * n);
  if (n == 0) {
    radius_ = cell_ = h_max_ = 0.0;
    dims_ = {0, 0, 0};
    sparse_ = false;
    cell_start_.assign(1, 0);
    identity_ = true;
    return;
  }
  if (n > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()))
    throw std::runtime_error("sph neighbours: too many particles for 32-bit indices");

  // Bounding box and h_max; the first non-finite value stops the build (serial, so the particle
  // named is always the first bad one).
  const double* const pos[3] = {ps.x.data(), ps.y.data(), ps.z.data()};
  std::array<double, 3> lo{pos[0][0], pos[1][0], pos[2][0]}, hi = lo;
  std::array<std::size_t, 3> i_lo{}, i_hi{};
  double h_max = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double xi = pos[0][i], yi = pos[1][i], zi = pos[2][i], hi_ = ps.h[i];
    if (!std::isfinite(xi) || !std::isfinite(yi) || !std::isfinite(zi)) {
      std::ostringstream s;
      s << "sph neighbours: " << particle_name(ps, i) << " has a non-finite position (" << xi
        << ", " << yi << ", " << zi << ") m";
      throw std::runtime_error(s.str());
    }
    if (!(hi_ > 0.0) || !std::isfinite(hi_)) {
      std::ostringstream s;
      s << "sph neighbours: " << particle_name(ps, i) << " has smoothing length h = " << hi_
        << " m (must be finite and > 0)";
      throw std::runtime_error(s.str());
    }
    h_max = std::max(h_max, hi_);
    for (int a = 0; a < 3; ++a) {
      const double v = pos[a][i];
      if (v < lo[a]) lo[a] = v, i_lo[a] = i;
      if (v > hi[a]) hi[a] = v, i_hi[a] = i;
    }
  }
  h_max_ = h_max;
  radius_ = params_.support_factor * h_max + params_.skin;
  // default R / 2: 125 cells of (R/2)^3 hold 15.6 R^3 of candidates against 27 R^3 for 27 cells
  // of R^3; measured 25 % faster on bench_sph (R / 3 is slower again: more, shorter rows)
  const double c_req = params_.cell_size > 0.0 ? params_.cell_size : 0.5 * radius_;
  // why the factors: the cell coordinates below are rounded (a few 1e-10 cells for 2^20 cells);
  // cells larger than requested by 1e-7 and a stencil of ceil(R / c + 1e-8) cells make sure
  // that a pair closer than R is never more than `reach` cells apart after rounding, while a
  // cell of exactly R keeps the 27-cell stencil.
  cell_ = c_req * (1.0 + 1e-7);
  const double reach = std::ceil(radius_ / cell_ + 1e-8);
  if (reach > kMaxReach)
    throw std::invalid_argument("SphNeighbours: cell size " + std::to_string(c_req) +
                                " m is less than 1/" + std::to_string(kMaxReach) +
                                " of the search radius " + std::to_string(radius_) + " m");
  reach_ = std::max(1, static_cast<int>(reach));
  const double inv = 1.0 / cell_;
  lo_ = lo;
  for (int a = 0; a < 3; ++a) {
    const double cells = (hi[a] - lo[a]) * inv;
    if (!(cells < kMaxCellsPerAxis)) {
      std::ostringstream s;
      s << "sph neighbours: the particles span " << (hi[a] - lo[a]) << " m along "
        << "xyz"[a] << ", more than 2^20 cells of " << cell_ << " m, from "
        << particle_name(ps, i_lo[a]) << " at " << lo[a] << " m to " << particle_name(ps, i_hi[a])
        << " at " << hi[a] << " m; a particle has probably left the model";
      throw std::runtime_error(s.str());
    }
    // same expression as the particle coordinates below, so no coordinate reaches dims
    dims_[a] = static_cast<std::int64_t>(cells) + 1;
  }
  const std::int64_t nx = dims_[0], ny = dims_[1];
  for (std::size_t i = 0; i < n; ++i) {
    std::int64_t c[3];
    for (int a = 0; a < 3; ++a) {
      // (x - lo) >= 0, so truncation is floor
      c[a] = std::min(static_cast<std::int64_t>((pos[a][i] - lo[a]) * inv), dims_[a] - 1);
      cell_ix_[3 * i + a] = static_cast<std::int32_t>(c[a]);
    }
    key_[i] = c[0] + nx * (c[1] + ny * c[2]);
  }

  const std::int64_t num_cells = dims_[0] * dims_[1] * dims_[2];
  sparse_ = num_cells > 4 * static_cast<std::int64_t>(n) + 4096;
  if (!sparse_) {
    // Counting sort by cell: stable, so ties stay in index order; O(n + cells), no comparisons.
    // grown geometrically: the box of a moving body grows a little at many rebuilds, and an
    // exact fit would reallocate at each of them, in the time loop
    const auto need = static_cast<std::size_t>(num_cells) + 1;
    if (cell_start_.capacity() < need) cell_start_.reserve(need + need / 2);
    cell_start_.assign(need, 0);
    for (std::size_t i = 0; i < n; ++i) ++cell_start_[static_cast<std::size_t>(key_[i]) + 1];
    for (std::size_t k = 1; k < cell_start_.size(); ++k) cell_start_[k] += cell_start_[k - 1];
    for (std::size_t i = 0; i < n; ++i)
      sorted_[static_cast<std::size_t>(cell_start_[static_cast<std::size_t>(key_[i])]++)] =
          static_cast<std::int32_t>(i);
    // the cursors now hold the end of each cell = the start of the next
    for (std::size_t k = cell_start_.size() - 1; k > 0; --k) cell_start_[k] = cell_start_[k - 1];
    cell_start_[0] = 0;
    occ_key_.clear();
    occ_start_.clear();
  } else {
    pairs_.resize(n);
    for (std::size_t i = 0; i < n; ++i) pairs_[i] = {key_[i], static_cast<std::int32_t>(i)};
    std::sort(pairs_.begin(), pairs_.end());  // (key, index) pairs are unique: a total order
    occ_key_.clear();
    occ_start_.clear();
    for (std::size_t k = 0; k < n; ++k) {
      sorted_[k] = pairs_[k].second;
      if (k == 0 || pairs_[k].first != pairs_[k - 1].first) {
        occ_key_.push_back(pairs_[k].first);
        occ_start_.push_back(static_cast<std::int32_t>(k));
      }
    }
    occ_start_.push_back(static_cast<std::int32_t>(n));
    cell_start_.clear();
  }
  identity_ = true;
  for (std::size_t k = 0; k < n && identity_; ++k)
    identity_ = sorted_[k] == static_cast<std::int32_t>(k);
}

std::span<const std::int32_t> SphNeighbours::sort_permutation(const ParticleStore& ps) {
  bin(ps);
  return {sorted_.data(), sorted_.size()};
}

void SphNeighbours::row_range(std::int64_t key0, std::int64_t key1, std::int32_t& begin,
                              std::int32_t& end) const {
  if (!sparse_) {
    begin = cell_start_[static_cast<std::size_t>(key0)];
    end = cell_start_[static_cast<std::size_t>(key1) + 1];
    return;
  }
  const auto a = std::lower_bound(occ_key_.begin(), occ_key_.end(), key0);
  const auto b = std::lower_bound(a, occ_key_.end(), key1 + 1);
  begin = occ_start_[static_cast<std::size_t>(a - occ_key_.begin())];
  end = occ_start_[static_cast<std::size_t>(b - occ_key_.begin())];
}

template <bool Identity>
void SphNeighbours::query(const ParticleStore& ps, std::size_t i, ChunkBuffer& out) const {
  const double* px = ps.x.data();
  const double* py = ps.y.data();
  const double* pz = ps.z.data();
  const double xi = px[i], yi = py[i], zi = pz[i];
  const double r2_max = radius_ * radius_;
  const std::int64_t c[3] = {cell_ix_[3 * i], cell_ix_[3 * i + 1], cell_ix_[3 * i + 2]};
  std::int64_t c0[3], c1[3];
  for (int a = 0; a < 3; ++a) {
    c0[a] = std::max<std::int64_t>(c[a] - reach_, 0);
    c1[a] = std::min<std::int64_t>(c[a] + reach_, dims_[a] - 1);
  }
  const std::int64_t nx = dims_[0], ny = dims_[1];
  // Rows of cells along x are consecutive keys, hence one contiguous range of sorted_; rows are
  // visited in ascending key order, so j comes out in cell order (ascending in a cell-sorted
  // store).
  std::array<std::int32_t, 2 * (2 * kMaxReach + 1) * (2 * kMaxReach + 1)> rows;
  std::size_t num_rows = 0;
  std::size_t candidates = 0;
  for (std::int64_t cz = c0[2]; cz <= c1[2]; ++cz) {
    for (std::int64_t cy = c0[1]; cy <= c1[1]; ++cy) {
      const std::int64_t row = nx * (cy + ny * cz);
      std::int32_t b, e;
      row_range(row + c0[0], row + c1[0], b, e);
      rows[2 * num_rows] = b;
      rows[2 * num_rows + 1] = e;
      ++num_rows;
      candidates += static_cast<std::size_t>(e - b);
    }
  }
  // why: every candidate is written and the cursor advances only for a hit (no unpredictable
  // branch, about 1 hit in 6 candidates); the buffer is grown beforehand to hold them all.
  const std::size_t first = out.used;
  if (out.v.size() < first + candidates) out.v.resize(2 * (first + candidates));
  std::int32_t* o = out.v.data() + first;
  std::size_t cnt = 0;
  const auto self = static_cast<std::int32_t>(i);
  // the candidates' positions in cell order: the store itself, or its copy in that order
  const double* qx = Identity ? px : sorted_x_.data();
  const double* qy = Identity ? py : sorted_y_.data();
  const double* qz = Identity ? pz : sorted_z_.data();
  for (std::size_t r = 0; r < num_rows; ++r) {
    const std::int32_t b = rows[2 * r], e = rows[2 * r + 1];
    std::int32_t s = b;
#if BLUNT_NBR_AVX512
    {
      // 8 candidates at a time (a row's candidates are consecutive in cell order), the hits'
      // particle indices compressed in a register and stored in order: the same distance test
      // (mul, add, no fma) and the same lists as the scalar loop below
      const __m512d vxi = _mm512_set1_pd(xi), vyi = _mm512_set1_pd(yi), vzi = _mm512_set1_pd(zi);
      const __m512d vr2 = _mm512_set1_pd(r2_max);
      const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
      const __m256i vself = _mm256_set1_epi32(self);
      for (; s < e; s += 8) {
        const int left = e - s;
        const auto in = static_cast<__mmask8>(left >= 8 ? 0xFFu : (1u << left) - 1u);
        const __m512d dx = _mm512_sub_pd(vxi, _mm512_maskz_loadu_pd(in, qx + s));
        const __m512d dy = _mm512_sub_pd(vyi, _mm512_maskz_loadu_pd(in, qy + s));
        const __m512d dz = _mm512_sub_pd(vzi, _mm512_maskz_loadu_pd(in, qz + s));
        const __m512d r2 = _mm512_add_pd(
            _mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)), _mm512_mul_pd(dz, dz));
        __m256i vj;
        if constexpr (Identity)
          vj = _mm256_add_epi32(_mm256_set1_epi32(s), lane);
        else
          vj = _mm256_maskz_loadu_epi32(in, sorted_.data() + s);
        const __mmask8 hit =
            _mm512_mask_cmp_pd_mask(in, r2, vr2, _CMP_LT_OQ) & _mm256_cmpneq_epi32_mask(vj, vself);
        const auto n_hit = static_cast<unsigned>(__builtin_popcount(hit));
        _mm256_mask_storeu_epi32(o + cnt, static_cast<__mmask8>((1u << n_hit) - 1u),
                                 _mm256_maskz_compress_epi32(hit, vj));
        cnt += n_hit;
      }
    }
#endif
    for (; s < e; ++s) {
      const std::int32_t j = Identity ? s : sorted_[static_cast<std::size_t>(s)];
      const double dx = xi - qx[s], dy = yi - qy[s], dz = zi - qz[s];
      const double r2 = dx * dx + dy * dy + dz * dz;
      o[cnt] = j;
      cnt += static_cast<std::size_t>((r2 < r2_max) & (j != self));
    }
  }
  out.used = first + cnt;
  // (no sort in a store not in cell order: the list stays in cell order, which is as fixed a
  // function of the positions as ascending order. Why: sorting the lists of the thorax's
  // lattice-ordered store took 60 % of its search; bench/README.md, "SPH")
}

void SphNeighbours::build(const ParticleStore& ps, Executor& ex) {
  bin(ps);
  ++builds_;
  const std::size_t n = ps.size();
  ptr_.resize(n + 1);
  ptr_[0] = 0;
  count_.resize(n);
  const std::size_t chunk = params_.chunk;
  const std::size_t num_chunks = (n + chunk - 1) / chunk;
  if (chunk_buf_.size() < num_chunks) chunk_buf_.resize(num_chunks);  // never shrinks: reuse

  // (pass names of at most 15 characters: std::string's small buffer, no allocation per build)
  // Pass 0 (a store not in cell order): the positions copied in cell order, each chunk its own
  // range of sorted_ (why: the search reads every candidate's position from 5 x 5 rows of cells
  // per particle; through sorted_ those reads were scattered, and the search took 5 times as
  // long as in a cell-ordered store)
  if (!identity_) {
    sorted_x_.resize(n);
    sorted_y_.resize(n);
    sorted_z_.resize(n);
    ex.run(ex.pass_id("sph.nbr.order"), num_chunks, [this, &ps](std::size_t c) {
      const std::size_t begin = c * params_.chunk;
      const std::size_t end = std::min(begin + params_.chunk, ps.size());
      for (std::size_t k = begin; k < end; ++k) {
        const auto j = static_cast<std::size_t>(sorted_[k]);
        sorted_x_[k] = ps.x[j];
        sorted_y_[k] = ps.y[j];
        sorted_z_[k] = ps.z[j];
      }
    });
  }
  // Pass 1: each chunk writes the lists of its particles into its own buffer (no shared writes).
  ex.run(ex.pass_id("sph.nbr.search"), num_chunks, [this, &ps](std::size_t c) {
    const std::size_t begin = c * params_.chunk;
    const std::size_t end = std::min(begin + params_.chunk, ps.size());
    ChunkBuffer& buf = chunk_buf_[c];
    buf.used = 0;
    for (std::size_t i = begin; i < end; ++i) {
      const std::size_t before = buf.used;
      if (identity_)
        query<true>(ps, i, buf);
      else
        query<false>(ps, i, buf);
      count_[i] = static_cast<std::int32_t>(buf.used - before);
    }
  });
  // Offsets: a serial prefix sum (n additions; the order is fixed anyway for integers).
  std::int64_t total = 0;
  for (std::size_t i = 0; i < n; ++i) {
    total += count_[i];
    if (total > std::numeric_limits<std::int32_t>::max())
      throw std::runtime_error("sph neighbours: more than 2^31 neighbour entries");
    ptr_[i + 1] = static_cast<std::int32_t>(total);
  }
  if (idx_.capacity() < static_cast<std::size_t>(total))  // geometric, as the cell grid
    idx_.reserve(static_cast<std::size_t>(total) + static_cast<std::size_t>(total) / 4);
  idx_.resize(static_cast<std::size_t>(total));
  // Pass 2: concatenate the chunk buffers.
  ex.run(ex.pass_id("sph.nbr.gather"), num_chunks, [this](std::size_t c) {
    const ChunkBuffer& buf = chunk_buf_[c];
    std::copy(buf.v.begin(), buf.v.begin() + static_cast<std::ptrdiff_t>(buf.used),
              idx_.begin() + ptr_[c * params_.chunk]);
  });

  ref_x_.assign(ps.x.begin(), ps.x.end());
  ref_y_.assign(ps.y.begin(), ps.y.end());
  ref_z_.assign(ps.z.begin(), ps.z.end());
}

double SphNeighbours::max_displacement(const ParticleStore& ps) const {
  const std::size_t n = std::min(ps.size(), ref_x_.size());
  double d2_max = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double dx = ps.x[i] - ref_x_[i], dy = ps.y[i] - ref_y_[i], dz = ps.z[i] - ref_z_[i];
    const double d2 = dx * dx + dy * dy + dz * dz;
    if (std::isnan(d2)) return d2;
    d2_max = std::max(d2_max, d2);
  }
  return std::sqrt(d2_max);
}

bool SphNeighbours::needs_rebuild(const ParticleStore& ps) const {
  if (builds_ == 0 || ps.size() != ref_x_.size()) return true;
  const double d_max = max_displacement(ps);
  double h_max = 0.0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (std::isnan(ps.h[i])) return true;
    h_max = std::max(h_max, ps.h[i]);
  }
  const double h_growth = std::max(0.0, h_max - h_max_);
  // !(<=): a NaN displacement asks for a rebuild, which then names the particle
  return !(2.0 * d_max + params_.support_factor * h_growth <= params_.skin);
}

}  // namespace blunt
