#include "core/PartnerSearch.hpp"

#include <immintrin.h>

#include <algorithm>
#include <bit>
#include <cmath>

#include "core/ThreadTeam.hpp"

namespace grains {

namespace {

// c + o for o in {-1, 0, 1}, periodic over [0, n): a compare instead of an integer
// division (nine per particle and pass were ~15% of a list build).
inline int wrapped(int c, int n) {
    return c < 0 ? c + n : (c >= n ? c - n : c);
}

}  // namespace

PartnerSearch::PartnerSearch(const ParticleStore& p, const Box& box, double skin,
                             const CellGrid* grid, int threads, AlignedBuffer<double>& storage)
    : x_(p.x.data()),
      y_(p.y.data()),
      r_(p.radius.data()),
      n_(p.size()),
      lx_(box.lx),
      ly_(box.ly),
      // The list needs no correctly rounded image: a product instead of the division per
      // axis and candidate. The two can pick different images only for a separation
      // within an ulp of half the box, where both images are equally far.
      invLx_(1.0 / box.lx),
      invLy_(1.0 / box.ly),
      skin_(skin),
      grid_(grid) {
    if (!grid_) return;
    const std::int32_t* members = grid_->members().data();
    storage.clear();  // nothing to keep: a storage that must grow copies nothing
    storage.resize(3 * n_);
    double* const xs = storage.data();
    double *const ys = xs + n_, *const rs = ys + n_;
    parallelFor(threads, n_, [&](std::size_t m) {
        const auto j = static_cast<std::size_t>(members[m]);
        xs[m] = x_[j];
        ys[m] = y_[j];
        rs[m] = r_[j];
    });
    memberX_ = xs, memberY_ = ys, memberR_ = rs;
}

void PartnerSearch::rows(std::size_t i0, std::size_t i1, AlignedBuffer<std::int32_t>& out,
                         std::int32_t* count) const {
    for (std::size_t i = i0; i < i1; ++i) {
        const std::size_t at = out.size();
        if (grid_)
            appendFromCells(i, out);
        else
            appendFromAll(i, out);
        std::sort(out.begin() + static_cast<std::ptrdiff_t>(at), out.end());
        count[i] = static_cast<std::int32_t>(out.size() - at);
    }
}

double PartnerSearch::distance2(std::size_t i, std::size_t j) const {
    double dx = x_[i] - x_[j], dy = y_[i] - y_[j];
    dx -= lx_ * std::nearbyint(dx * invLx_);
    dy -= ly_ * std::nearbyint(dy * invLy_);
    return dx * dx + dy * dy;
}

// The three cells of a row of the stencil are consecutive in the grid, and so are their
// members, unless the row wraps: then two runs.
void PartnerSearch::appendFromCells(std::size_t i, AlignedBuffer<std::int32_t>& out) const {
    const CellGrid& g = *grid_;
    const int c = g.cellOf(i), nx = g.nx(), cx = c % nx, cy = c / nx;
    std::int32_t runs[6][2];
    int count = 0;
    std::size_t room = 0;
    auto run = [&](int first, int last) {  // cells [first, last] of one grid row
        runs[count][0] = g.start(first);
        runs[count][1] = g.start(last + 1);
        room += static_cast<std::size_t>(runs[count][1] - runs[count][0]);
        ++count;
    };
    for (int oy = -1; oy <= 1; ++oy) {
        const int row = wrapped(cy + oy, g.ny()) * nx;
        if (cx == 0) {
            run(row, row + 1);
            run(row + nx - 1, row + nx - 1);
        } else if (cx == nx - 1) {
            run(row + nx - 2, row + nx - 1);
            run(row, row);
        } else {
            run(row + cx - 1, row + cx + 1);
        }
    }
    std::size_t k = out.size();
    out.resize(k + room + 8);  // a scan stores whole batches of 8
    for (int q = 0; q < count; ++q) k += scanMembers(i, runs[q][0], runs[q][1], out.data() + k);
    out.resize(k);
}

void PartnerSearch::appendFromAll(std::size_t i, AlignedBuffer<std::int32_t>& out) const {
    for (std::size_t j = i + 1; j < n_; ++j) {
        const double cut = r_[i] + r_[j] + skin_;
        if (distance2(i, j) < cut * cut) out.push_back(static_cast<std::int32_t>(j));
    }
}

std::size_t PartnerSearch::scanMembers(std::size_t i, std::int32_t m0, std::int32_t m1,
                                       std::int32_t* out) const {
    const std::int32_t* members = grid_->members().data();
    std::size_t k = 0;
#if defined(__AVX512F__) && defined(__AVX512VL__)
    // Eight candidates at a time from contiguous loads, the partners kept by a mask and
    // packed into a register stored whole (one candidate in four or five passes, at
    // random: a branch per candidate mispredicted; the scalar loop below took ~11
    // cycles per candidate). The packing store to memory is microcoded on AMD's cores.
    const __m512d xi = _mm512_set1_pd(x_[i]), yi = _mm512_set1_pd(y_[i]);
    const __m512d ri = _mm512_set1_pd(r_[i]), skin = _mm512_set1_pd(skin_);
    const __m512d lx = _mm512_set1_pd(-lx_), ly = _mm512_set1_pd(-ly_);
    const __m512d invLx = _mm512_set1_pd(invLx_), invLy = _mm512_set1_pd(invLy_);
    const __m256i self = _mm256_set1_epi32(static_cast<std::int32_t>(i));
    constexpr int kNearest = _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC;
    for (std::int32_t m = m0; m < m1; m += 8) {
        const std::int32_t left = m1 - m;
        const auto valid = static_cast<__mmask8>(left >= 8 ? 0xFF : (1u << left) - 1u);
        const __m256i j = _mm256_maskz_loadu_epi32(valid, members + m);
        const __m512d xj = _mm512_maskz_loadu_pd(valid, memberX_ + m);
        const __m512d yj = _mm512_maskz_loadu_pd(valid, memberY_ + m);
        const __m512d rj = _mm512_maskz_loadu_pd(valid, memberR_ + m);
        __m512d dx = _mm512_sub_pd(xi, xj), dy = _mm512_sub_pd(yi, yj);
        dx = _mm512_fmadd_pd(
            lx, _mm512_maskz_roundscale_pd(0xFF, _mm512_mul_pd(dx, invLx), kNearest), dx);
        dy = _mm512_fmadd_pd(
            ly, _mm512_maskz_roundscale_pd(0xFF, _mm512_mul_pd(dy, invLy), kNearest), dy);
        const __m512d d2 = _mm512_fmadd_pd(dx, dx, _mm512_mul_pd(dy, dy));
        const __m512d cut = _mm512_add_pd(_mm512_add_pd(ri, rj), skin);
        const __mmask8 keep = _mm512_mask_cmp_pd_mask(_mm256_mask_cmpgt_epi32_mask(valid, j, self),
                                                      d2, _mm512_mul_pd(cut, cut), _CMP_LT_OQ);
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + k),
                            _mm256_maskz_compress_epi32(keep, j));
        k += static_cast<std::size_t>(std::popcount(static_cast<unsigned>(keep)));
    }
#else
    // Every candidate is stored and the cursor advances by the test, without a branch:
    // about one candidate in four passes, at random, which a branch mispredicted.
    for (std::int32_t m = m0; m < m1; ++m) {
        const std::int32_t j = members[m];
        const auto ju = static_cast<std::size_t>(j);
        const double cut = r_[i] + r_[ju] + skin_;
        out[k] = j;
        k += static_cast<std::size_t>((ju > i) & (distance2(i, ju) < cut * cut));
    }
#endif
    return k;
}

}  // namespace grains
