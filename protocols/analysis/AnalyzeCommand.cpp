#include "protocols/analysis/AnalyzeCommand.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <limits>
#include <map>
#include <numbers>
#include <numeric>
#include <ostream>
#include <regex>
#include <set>
#include <sstream>

#include "core/Error.hpp"
#include "core/config/SceneParser.hpp"
#include "core/io/AtomicFile.hpp"
#include "core/io/Hdf5File.hpp"
#include "protocols/ResultFile.hpp"
#include "protocols/analysis/AvalancheCatalogue.hpp"
#include "protocols/analysis/DamageModulus.hpp"
#include "protocols/analysis/LoadCurveStatistics.hpp"
#include "protocols/analysis/MohrCoulomb.hpp"
#include "protocols/analysis/StrainCorrelation.hpp"
#include "protocols/analysis/StrainField.hpp"

namespace grains {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const std::vector<std::string> kKinds = {"load", "strain", "correlation", "avalanches", "damage"};

// ---- the run file ----------------------------------------------------------------------

struct ProtocolEntry {
    int index = 0;
    std::string kind;
    std::string path;  // .../protocols/<i>_<kind>
};

struct SampleEntry {
    std::string path;  // /samples/<k> or /points/<p>/samples/<k>
    std::int64_t index = 0;
    double wallSeconds = 0.0;
    std::vector<ProtocolEntry> protocols;
};

struct PointEntry {
    std::int64_t index = 0;
    std::string source;  // the group holding the samples
    double mu = kNaN, p0 = kNaN;
    std::vector<SampleEntry> samples;
};

struct RunFile {
    std::string path;
    bool sceneParsed = false;
    SceneConfig scene;
    std::vector<PointEntry> points;
};

std::int64_t parseIndex(const std::string& name, const std::string& where) {
    try {
        std::size_t used = 0;
        const long long v = std::stoll(name, &used);
        if (used == 0) throw std::invalid_argument(name);
        return v;
    } catch (const std::exception&) {
        throw InputError(where + ": unexpected group name '" + name + "' (expected a number)");
    }
}

std::vector<std::string> numericChildren(const Hdf5File& f, const std::string& group) {
    std::vector<std::string> names = f.children(group);
    std::vector<std::pair<std::int64_t, std::string>> keyed;
    for (const auto& n : names) keyed.emplace_back(parseIndex(n, f.path() + ": " + group), n);
    std::sort(keyed.begin(), keyed.end());
    std::vector<std::string> out;
    for (auto& [k, n] : keyed) out.push_back(n);
    return out;
}

std::vector<SampleEntry> listSamples(const Hdf5File& f, const std::string& group) {
    std::vector<SampleEntry> out;
    for (const auto& k : numericChildren(f, group)) {
        SampleEntry s;
        s.path = group + "/" + k;
        s.index = parseIndex(k, f.path() + ": " + group);
        if (f.hasAttribute(s.path, "wall_seconds"))
            s.wallSeconds = f.readDoubleAttribute(s.path, "wall_seconds");
        const std::string pg = s.path + "/protocols";
        if (f.exists(pg)) {
            for (const auto& name : f.children(pg)) {
                ProtocolEntry p;
                const auto us = name.find('_');
                p.index = static_cast<int>(parseIndex(name.substr(0, us), f.path() + ": " + pg));
                p.path = pg + "/" + name;
                p.kind = f.hasAttribute(p.path, "kind")
                             ? f.readStringAttribute(p.path, "kind")
                             : (us == std::string::npos ? "" : name.substr(us + 1));
                s.protocols.push_back(p);
            }
            std::sort(
                s.protocols.begin(), s.protocols.end(),
                [](const ProtocolEntry& a, const ProtocolEntry& b) { return a.index < b.index; });
        }
        out.push_back(std::move(s));
    }
    return out;
}

// The resolved scene stored in the file; a lammps_data path that no longer exists is
// dropped (the analysis needs the protocols' parameters, not the initial state).
bool parseStoredScene(const std::string& text, const std::string& source, SceneConfig& scene) {
    try {
        scene = parseSceneText(text, source);
        return true;
    } catch (const InputError&) {
    }
    try {
        const std::string cleaned = std::regex_replace(
            text, std::regex(R"((^|\n)\s*lammps_data\s*=[^\n]*)"), "$1lammps_data = \"\"");
        scene = parseSceneText(cleaned, source);
        return true;
    } catch (const InputError&) {
        return false;
    }
}

RunFile openRunFile(const Hdf5File& f) {
    const std::string& file = f.path();
    if (!f.hasAttribute("/", "layout"))
        throw InputError(file + ": not a grains result file (no layout attribute on /)");
    std::string layout;
    try {
        layout = f.readStringAttribute("/", "layout");
    } catch (const InputError&) {
        throw InputError(file +
                         ": not a grains result file (the layout attribute is not a string)");
    }
    if (layout.rfind("grains-run-", 0) != 0)
        throw InputError(file + ": not a grains result file (layout '" + layout + "')");
    RunFile run;
    run.path = file;
    if (f.hasAttribute("/", "scene"))
        run.sceneParsed =
            parseStoredScene(f.readStringAttribute("/", "scene"), file + ":/scene", run.scene);
    if (f.exists("/points")) {
        for (const auto& p : numericChildren(f, "/points")) {
            PointEntry pt;
            pt.index = parseIndex(p, file + ": /points");
            const std::string pg = "/points/" + p;
            pt.source = pg + "/samples";
            if (f.hasAttribute(pg, "mu")) pt.mu = f.readDoubleAttribute(pg, "mu");
            if (f.hasAttribute(pg, "p0")) pt.p0 = f.readDoubleAttribute(pg, "p0");
            if (f.exists(pt.source)) pt.samples = listSamples(f, pt.source);
            run.points.push_back(std::move(pt));
        }
    } else if (f.exists("/samples")) {
        PointEntry pt;
        pt.source = "/samples";
        if (run.sceneParsed) {
            pt.mu = run.scene.contact.mu;
            for (const auto& pc : run.scene.protocols)
                if (pc.numbers.count("p0") && pc.kind != "compress") {
                    pt.p0 = pc.number("p0");
                    break;
                }
            if (std::isnan(pt.p0))
                for (const auto& pc : run.scene.protocols)
                    if (pc.numbers.count("p0")) {
                        pt.p0 = pc.number("p0");
                        break;
                    }
        }
        pt.samples = listSamples(f, "/samples");
        run.points.push_back(std::move(pt));
    }
    std::size_t samples = 0;
    for (const auto& p : run.points) samples += p.samples.size();
    if (samples == 0)
        throw InputError(file + ": holds no samples (neither /samples nor /points/<p>/samples)");
    return run;
}

// The rows of a sample's series that belong to protocol `index`, for the given columns.
struct Rows {
    std::map<std::string, std::vector<double>> columns;
    std::size_t size() const { return columns.empty() ? 0 : columns.begin()->second.size(); }
    const std::vector<double>& operator[](const std::string& name) const {
        return columns.at(name);
    }
};

Rows protocolRows(const Hdf5File& f, const SampleEntry& s, int index,
                  const std::vector<std::string>& names) {
    const std::string g = s.path + "/series";
    if (!f.exists(g + "/protocol"))
        throw InputError(f.path() + ": " + g + " has no 'protocol' column");
    const std::vector<double> protocol = f.readDoubleArray(g + "/protocol");
    Rows rows;
    for (const auto& n : names) {
        if (!f.exists(g + "/" + n))
            throw InputError(f.path() + ": " + g + " has no '" + n + "' column");
        const std::vector<double> all = f.readDoubleArray(g + "/" + n);
        if (all.size() != protocol.size())
            throw InputError(f.path() + ": " + g + "/" + n +
                             " has a different length than the protocol column");
        std::vector<double>& col = rows.columns[n];
        for (std::size_t i = 0; i < all.size(); ++i)
            if (protocol[i] == static_cast<double>(index)) col.push_back(all[i]);
    }
    return rows;
}

const ProtocolEntry* firstProtocol(const SampleEntry& s, const std::string& kind) {
    for (const auto& p : s.protocols)
        if (p.kind == kind) return &p;
    return nullptr;
}

double attributeOr(const Hdf5File& f, const std::string& path, const std::string& name,
                   double fallback) {
    return f.hasAttribute(path, name) ? f.readDoubleAttribute(path, name) : fallback;
}

MeanStdErr meanStdErr(const std::vector<double>& v) {
    MeanStdErr m;
    if (v.empty()) return m;
    const double n = static_cast<double>(v.size());
    m.mean = std::accumulate(v.begin(), v.end(), 0.0) / n;
    if (v.size() >= 2) {
        double ss = 0.0;
        for (double x : v) ss += (x - m.mean) * (x - m.mean);
        m.stdErr = std::sqrt(ss / (n - 1.0) / n);
    }
    return m;
}

// Jackknife standard error sqrt((n-1)/n sum (x_j - mean)^2) over the finite replicates.
double jackknifeStdErr(const std::vector<double>& replicates) {
    std::vector<double> v;
    for (double x : replicates)
        if (std::isfinite(x)) v.push_back(x);
    if (v.size() < 2) return kNaN;
    const double n = static_cast<double>(v.size());
    const double mean = std::accumulate(v.begin(), v.end(), 0.0) / n;
    double ss = 0.0;
    for (double x : v) ss += (x - mean) * (x - mean);
    return std::sqrt((n - 1.0) / n * ss);
}

// ---- results ---------------------------------------------------------------------------

struct LoadResult {
    bool present = false;
    LoadCurveSummary summary;
    std::vector<std::int64_t> samples;
    std::vector<LoadCurvePeak> peaks;
    std::vector<std::int64_t> stressSamples;
    std::vector<double> stressSigmaF, stressEpsF, stressFailed;
};

struct DropEntry {
    std::size_t sample = 0;  // index into the point's samples
    std::int64_t drop = 0;
    std::string path;
    double epsStart = 0, epsEnd = 0, sigmaStart = 0, sigmaEnd = 0;
    bool postPeak = false, used = false;
    double shearMean = kNaN, shearStdDev = kNaN;
    std::size_t degenerate = 0;
};

struct StrainResult {
    bool present = false;
    std::size_t dropsRecorded = 0, used = 0;
    int nx = 0, ny = 0;
    double lx = 0, ly = 0;
    std::vector<DropEntry> drops;
    std::vector<std::vector<float>> fields;  // the used drops' shear fields, in drops order
    std::vector<std::size_t> fieldSample;    // sample of each field
    std::vector<std::size_t> fieldDrop;      // index into drops
    std::size_t typical = 0, largest = 0;    // indices into fields
};

struct AngularSummary {
    TwoPeakFit peaks;
    bool peaksOk = false;
    Cos4Fit cos4;
};

struct CorrelationResult {
    bool present = false;
    std::size_t fields = 0, samples = 0;
    double rMin = 0, rMax = 0;
    CorrelationMap map;
    std::vector<RadialProfile> cuts;
    AngularProfile angular;
    AngularSummary shape;
    double peak1JackErr = kNaN, peak2JackErr = kNaN, cos4JackErr = kNaN;
    MohrCoulomb mohr;
    bool mohrOk = false;
    std::vector<double> fitTheta;
    std::vector<int> fitIsPeak;
    std::vector<PowerLawFit> fits;
    std::vector<PowerLawBootstrap> boots;
    std::vector<int> fitOk, bootOk;
    std::vector<double> nuJackErr;
};

struct AvalancheResult {
    bool present = false;
    std::vector<std::int64_t> seriesSample;  // sample index of each series
    std::vector<double> seriesSigmaF, seriesBaseline, seriesThreshold, seriesStep;
    std::vector<Avalanche> list;
    std::vector<double> edges, uniformEdges;
    std::vector<AvalancheBin> bins, uniformBins;
    ExponentialFit expFit;
    PowerLawFit powFit;
    bool expOk = false, powOk = false;
    std::string expError, powError;
};

struct DamageResult {
    bool present = false;
    DamageCurve curve;
    std::vector<std::int64_t> samples;
    std::vector<double> levelFractions;
    std::vector<double> sigmaF;
    std::vector<std::vector<double>> g, gRun, sigmaLevel;  // per sample, per level
};

struct PointResult {
    const PointEntry* point = nullptr;
    double wallSeconds = 0.0;
    LoadResult load;
    StrainResult strain;
    CorrelationResult correlation;
    AvalancheResult avalanches;
    DamageResult damage;
    std::vector<std::string> notes;  // why a measurement was skipped
};

// ---- measurements ----------------------------------------------------------------------

// Strain-controlled peaks per sample (also needed to select post-peak drops).
void measureLoad(const Hdf5File& f, const PointEntry& pt, const AnalyzeOptions& o, LoadResult& r,
                 std::map<std::size_t, double>& epsF) {
    LoadCurveStatistics stats;
    for (std::size_t i = 0; i < pt.samples.size(); ++i) {
        const SampleEntry& s = pt.samples[i];
        if (const ProtocolEntry* p = firstProtocol(s, "biaxial_strain")) {
            const Rows rows = protocolRows(f, s, p->index, {"eps", "sigma", "eps_v"});
            if (rows.size() < 2) continue;
            try {
                const LoadCurvePeak peak =
                    stats.addSeries(rows["eps"], rows["sigma"], rows["eps_v"]);
                r.samples.push_back(s.index);
                r.peaks.push_back(peak);
                epsF[i] = peak.epsF;
                if (o.yieldFraction < 1.0) {
                    const auto& sig = rows["sigma"];
                    const auto first = std::find_if(sig.begin(), sig.end(), [&](double v) {
                        return v >= o.yieldFraction * peak.sigmaF;
                    });
                    epsF[i] = rows["eps"][static_cast<std::size_t>(first - sig.begin())];
                }
            } catch (const InputError& e) {
                throw InputError(f.path() + ": " + s.path + ": load curve: " + e.what());
            }
        }
        if (const ProtocolEntry* p = firstProtocol(s, "biaxial_stress")) {
            r.stressSamples.push_back(s.index);
            r.stressSigmaF.push_back(attributeOr(f, p->path, "sigma_f", kNaN));
            r.stressEpsF.push_back(attributeOr(f, p->path, "eps_f", kNaN));
            r.stressFailed.push_back(attributeOr(f, p->path, "failed", kNaN));
        }
    }
    r.present = !r.peaks.empty() || !r.stressSamples.empty();
    if (!r.peaks.empty()) r.summary = stats.summary();
}

void measureStrain(const Hdf5File& f, const PointEntry& pt, const AnalyzeOptions& o,
                   const std::map<std::size_t, double>& epsF, StrainResult& r) {
    // Every recorded drop, then the selection.
    for (std::size_t i = 0; i < pt.samples.size(); ++i) {
        const SampleEntry& s = pt.samples[i];
        const std::string dg = s.path + "/drops";
        if (!f.exists(dg)) continue;
        const auto peak = epsF.find(i);
        for (const auto& name : numericChildren(f, dg)) {
            DropEntry d;
            d.sample = i;
            d.drop = parseIndex(name, f.path() + ": " + dg);
            d.path = dg + "/" + name;
            d.epsStart = f.readDoubleAttribute(d.path, "eps_start");
            d.epsEnd = attributeOr(f, d.path, "eps_end", kNaN);
            d.sigmaStart = attributeOr(f, d.path, "sigma_start", kNaN);
            d.sigmaEnd = attributeOr(f, d.path, "sigma_end", kNaN);
            d.postPeak = peak != epsF.end() && d.epsStart > peak->second;
            d.used = o.allDrops || d.postPeak;
            r.drops.push_back(d);
        }
    }
    r.dropsRecorded = r.drops.size();
    for (const auto& d : r.drops) r.used += d.used ? 1 : 0;
    if (r.used == 0) return;

    // One grid for the whole point: spacing w/2 on the mean start box of the used drops.
    double lx = 0, ly = 0;
    for (const auto& d : r.drops)
        if (d.used)
            lx += f.readDoubleAttribute(d.path, "lx_start"),
                ly += f.readDoubleAttribute(d.path, "ly_start");
    lx /= static_cast<double>(r.used);
    ly /= static_cast<double>(r.used);
    r.lx = lx, r.ly = ly;
    r.nx = std::max(4, static_cast<int>(std::lround(lx / (0.5 * o.width))));
    r.ny = std::max(4, static_cast<int>(std::lround(ly / (0.5 * o.width))));
    StrainFieldOptions fo;
    fo.width = o.width;
    fo.nx = r.nx;
    fo.ny = r.ny;

    std::map<std::size_t, std::vector<double>> radii;
    for (std::size_t k = 0; k < r.drops.size(); ++k) {
        DropEntry& d = r.drops[k];
        if (!d.used) continue;
        const SampleEntry& s = pt.samples[d.sample];
        auto rad = radii.find(d.sample);
        if (rad == radii.end()) {
            if (!f.exists(s.path + "/final/radius"))
                throw InputError(f.path() + ": " + s.path + " has drops but no final/radius");
            rad = radii.emplace(d.sample, f.readDoubleArray(s.path + "/final/radius")).first;
        }
        const auto xs = f.readDoubleArray(d.path + "/x_start"),
                   ys = f.readDoubleArray(d.path + "/y_start");
        const auto xe = f.readDoubleArray(d.path + "/x_end"),
                   ye = f.readDoubleArray(d.path + "/y_end");
        const std::size_t n = xs.size();
        if (ys.size() != n || xe.size() != n || ye.size() != n || rad->second.size() != n)
            throw InputError(f.path() + ": " + d.path +
                             ": positions and radii have different lengths");
        std::vector<Eigen::Vector2d> start(n), end(n);
        for (std::size_t i = 0; i < n; ++i) start[i] = {xs[i], ys[i]}, end[i] = {xe[i], ye[i]};
        ParticleInterval in{
            start,
            end,
            rad->second,
            {f.readDoubleAttribute(d.path, "lx_start"), f.readDoubleAttribute(d.path, "ly_start")},
            {f.readDoubleAttribute(d.path, "lx_end"), f.readDoubleAttribute(d.path, "ly_end")}};
        StrainField field;
        try {
            field = computeStrainField(in, fo);
        } catch (const InputError& e) {
            throw InputError(f.path() + ": " + d.path + ": strain field: " + e.what() +
                             " (try a smaller --width)");
        }
        d.degenerate = field.degenerateNodes;
        if (field.degenerateNodes > 0) {
            d.used = false;  // StrainCorrelation refuses holes; say so in the counts
            continue;
        }
        const MeanStdErr m = meanStdErr(field.shear);
        d.shearMean = m.mean;
        d.shearStdDev = m.stdErr * std::sqrt(static_cast<double>(field.shear.size()));
        std::vector<float> shear(field.shear.size());
        for (std::size_t i = 0; i < shear.size(); ++i)
            shear[i] = static_cast<float>(field.shear[i]);
        r.fields.push_back(std::move(shear));
        r.fieldSample.push_back(d.sample);
        r.fieldDrop.push_back(k);
    }
    r.used = r.fields.size();
    if (r.fields.empty()) return;
    r.present = true;
    // Typical: the median stress drop among the used ones; largest: the biggest.
    std::vector<std::size_t> order(r.fields.size());
    std::iota(order.begin(), order.end(), 0);
    const auto size = [&](std::size_t j) {
        const DropEntry& d = r.drops[r.fieldDrop[j]];
        return d.sigmaStart - d.sigmaEnd;
    };
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return size(a) < size(b); });
    r.typical = order[order.size() / 2];
    r.largest = order.back();
}

std::vector<double> toDouble(const std::vector<float>& v) {
    return {v.begin(), v.end()};
}

AngularSummary angularShape(const AngularProfile& profile) {
    AngularSummary s;
    try {
        s.peaks = fitTwoGaussianPeaks(profile);
        s.peaksOk = s.peaks.converged;
    } catch (const InputError&) {
        s.peaksOk = false;
    }
    s.cos4 = fitCos4(profile);
    return s;
}

void measureCorrelation(const PointEntry& pt, const AnalyzeOptions& o, const StrainResult& strain,
                        CorrelationResult& r) {
    if (!strain.present) return;
    const double lmin = std::min(strain.lx, strain.ly);
    r.rMin = o.rMin > 0 ? o.rMin : 2.0 * o.width;
    r.rMax = o.rMax > 0 ? o.rMax : 0.25 * lmin;
    if (!(r.rMax > r.rMin))
        throw InputError("correlation: the fit range [" + std::to_string(r.rMin) + ", " +
                         std::to_string(r.rMax) + "] is empty for a box of " +
                         std::to_string(lmin) + " (set rMin, rMax)");
    StrainCorrelation all(strain.nx, strain.ny, strain.lx, strain.ly, {.keepFields = true});
    std::set<std::size_t> sampleSet(strain.fieldSample.begin(), strain.fieldSample.end());
    for (const auto& fld : strain.fields) all.add(toDouble(fld));
    r.present = true;
    r.fields = all.count();
    r.samples = sampleSet.size();
    r.map = all.map();
    r.angular = all.angularProfile(r.rMin, r.rMax, o.angles);
    r.shape = angularShape(r.angular);
    if (r.shape.peaksOk && std::isfinite(pt.mu) && pt.mu >= 0.0) {
        r.mohr =
            compareMohrCoulomb(pt.mu, r.shape.peaks.thetaPeak1Deg, r.shape.peaks.thetaPeak2Deg);
        r.mohrOk = true;
    }
    std::vector<double> angles = o.cutAngles;
    std::vector<int> isPeak(angles.size(), 0);
    if (r.shape.peaksOk)
        for (double t : {r.shape.peaks.thetaPeak1Deg, r.shape.peaks.thetaPeak2Deg}) {
            angles.push_back(std::round(t * 10.0) / 10.0);
            isPeak.push_back(1);
        }
    const double rCut = 0.5 * lmin;
    for (double t : angles) r.cuts.push_back(all.radialCut(t, rCut));
    r.fitTheta = angles;
    r.fitIsPeak = isPeak;
    for (std::size_t a = 0; a < angles.size(); ++a) {
        PowerLawFit fit;
        PowerLawBootstrap boot;
        int ok = 1, bok = 1;
        try {
            fit = all.fitPowerLaw(angles[a], r.rMin, r.rMax, o.fitPoints);
        } catch (const InputError&) {
            ok = 0;
        }
        try {
            if (o.bootstrap >= 2 && all.count() >= 2)
                boot = all.bootstrapPowerLaw(angles[a], r.rMin, r.rMax, o.fitPoints, o.bootstrap,
                                             1000 + static_cast<std::uint64_t>(a));
            else
                bok = 0;
        } catch (const InputError&) {
            bok = 0;
        }
        r.fits.push_back(fit);
        r.boots.push_back(boot);
        r.fitOk.push_back(ok);
        r.bootOk.push_back(bok);
    }
    // Jackknife over samples: the drops of one sample are not independent of each other,
    // so leave whole samples out.
    r.nuJackErr.assign(angles.size(), kNaN);
    if (sampleSet.size() >= 3) {
        std::vector<double> p1, p2, c4;
        std::vector<std::vector<double>> nu(angles.size());
        for (std::size_t leave : sampleSet) {
            StrainCorrelation part(strain.nx, strain.ny, strain.lx, strain.ly);
            for (std::size_t j = 0; j < strain.fields.size(); ++j)
                if (strain.fieldSample[j] != leave) part.add(toDouble(strain.fields[j]));
            const AngularSummary s = angularShape(part.angularProfile(r.rMin, r.rMax, o.angles));
            c4.push_back(s.cos4.amplitude);
            if (s.peaksOk && r.shape.peaksOk) {
                p1.push_back(s.peaks.thetaPeak1Deg);
                p2.push_back(s.peaks.thetaPeak2Deg);
            }
            for (std::size_t a = 0; a < angles.size(); ++a) {
                try {
                    nu[a].push_back(
                        part.fitPowerLaw(angles[a], r.rMin, r.rMax, o.fitPoints).exponent);
                } catch (const InputError&) {
                }
            }
        }
        r.peak1JackErr = jackknifeStdErr(p1);
        r.peak2JackErr = jackknifeStdErr(p2);
        r.cos4JackErr = jackknifeStdErr(c4);
        for (std::size_t a = 0; a < angles.size(); ++a) r.nuJackErr[a] = jackknifeStdErr(nu[a]);
    }
}

void measureAvalanches(const Hdf5File& f, const PointEntry& pt, const AnalyzeOptions& o,
                       AvalancheResult& r) {
    AvalancheOptions ao;
    ao.madFactor = o.madFactor;
    AvalancheCatalogue catalogue(ao);
    double lowest = 0.0;
    for (const SampleEntry& s : pt.samples) {
        const ProtocolEntry* p = firstProtocol(s, "biaxial_stress");
        if (!p) continue;
        const Rows rows = protocolRows(f, s, p->index, {"time", "eps"});
        if (rows.size() < 4) continue;
        const double sigmaF = f.readDoubleAttribute(p->path, "sigma_f");
        // The imposed stress of the uniform ramp: sigma = rate (t - t0), and the protocol
        // stores sigma_f = rate (t_last - t0), so no scene parameter is needed.
        const std::vector<double>& t = rows["time"];
        const double span = t.back() - t.front();
        if (!(span > 0.0) || !(sigmaF > 0.0)) continue;
        std::vector<double> sigma(t.size());
        for (std::size_t i = 0; i < t.size(); ++i) sigma[i] = sigmaF * (t[i] - t.front()) / span;
        ComplianceSeries c;
        try {
            c = catalogue.addSeries(sigma, rows["eps"], sigmaF);
        } catch (const InputError& e) {
            throw InputError(f.path() + ": " + s.path + ": avalanches: " + e.what());
        }
        r.seriesSample.push_back(s.index);
        r.seriesSigmaF.push_back(sigmaF);
        r.seriesBaseline.push_back(c.baseline.empty() ? kNaN : c.baseline.front());
        r.seriesThreshold.push_back(c.threshold.empty() ? kNaN : c.threshold.front());
        const double step = sigmaF / static_cast<double>(t.size() - 1);
        r.seriesStep.push_back(step);
        lowest = std::max(lowest, 10.0 * step / sigmaF);
    }
    if (r.seriesSample.empty()) return;
    r.present = true;
    r.list = catalogue.avalanches();
    const double low = o.deltaLow > 0 ? o.deltaLow : std::max(1e-3, lowest);
    r.edges = AvalancheCatalogue::logEdges(low, 1.0, std::max(2, o.deltaBins));
    r.edges.insert(r.edges.begin(), 0.0);  // the plateau bin [0, low)
    r.bins = catalogue.binByDelta(r.edges);
    r.uniformEdges = AvalancheCatalogue::uniformEdges(0.0, 1.0, 50);
    r.uniformBins = catalogue.binByDelta(r.uniformEdges);
    // Fits over the log bins only (the first bin is the plateau below `low`).
    const std::span<const AvalancheBin> logBins(r.bins.data() + 1, r.bins.size() - 1);
    try {
        r.expFit = fitMaxSizeExponential(logBins, o.fitDeltaMin, o.fitDeltaMax);
        r.expOk = true;
    } catch (const InputError& e) {
        r.expError = e.what();
    }
    try {
        r.powFit = fitMaxSizePowerLaw(logBins, o.fitDeltaMin, o.fitDeltaMax);
        r.powOk = true;
    } catch (const InputError& e) {
        r.powError = e.what();
    }
}

void measureDamage(const Hdf5File& f, const RunFile& run, const PointEntry& pt,
                   const AnalyzeOptions& o, DamageResult& r) {
    DamageModulusOptions dopt;
    dopt.g0Levels = o.g0Levels;
    // The window is exactly one period of the last cycle; loaded samples may still creep.
    dopt.removeDrift = true;
    DamageModulus damage(dopt);
    for (const SampleEntry& s : pt.samples) {
        const ProtocolEntry* p = firstProtocol(s, "oscillate");
        if (!p) continue;
        if (!run.sceneParsed)
            throw InputError(
                f.path() +
                ": damage: the stored scene cannot be read (needed for the oscillation period)");
        if (static_cast<std::size_t>(p->index) >= run.scene.protocols.size() ||
            run.scene.protocols[static_cast<std::size_t>(p->index)].kind != "oscillate")
            throw InputError(f.path() + ": " + p->path + ": does not match protocol " +
                             std::to_string(p->index) + " of the stored scene");
        const ProtocolConfig& pc = run.scene.protocols[static_cast<std::size_t>(p->index)];
        const double dt = run.scene.run.dt;
        const auto cycleSteps = static_cast<std::int64_t>(
            std::llround(2.0 * std::numbers::pi / pc.number("omega") / dt));
        const auto every = static_cast<std::int64_t>(pc.number("record_every"));
        const auto cycleRows = static_cast<std::size_t>((cycleSteps + every - 1) / every);
        const std::vector<double> levels = f.readDoubleArray(p->path + "/levels");
        const std::vector<double> gRun = f.exists(p->path + "/G")
                                             ? f.readDoubleArray(p->path + "/G")
                                             : std::vector<double>(levels.size(), kNaN);
        const double sigmaF = f.readDoubleAttribute(p->path, "sigma_f");
        const Rows rows = protocolRows(f, s, p->index, {"step", "sigma", "eps"});
        // Every level restarts from the intact packing: the step count falls back there.
        std::vector<std::size_t> begin{0};
        const std::vector<double>& step = rows["step"];
        for (std::size_t i = 1; i < step.size(); ++i)
            if (step[i] < step[i - 1]) begin.push_back(i);
        if (begin.size() != levels.size())
            throw InputError(f.path() + ": " + s.path + ": oscillate series has " +
                             std::to_string(begin.size()) + " level segments for " +
                             std::to_string(levels.size()) + " levels");
        begin.push_back(step.size());
        std::vector<OscillationRecord> records;
        for (std::size_t l = 0; l < levels.size(); ++l) {
            const std::size_t n = begin[l + 1] - begin[l];
            if (n < cycleRows)
                throw InputError(f.path() + ": " + s.path + ": oscillate level " +
                                 std::to_string(l) + " has fewer rows than one cycle");
            const std::size_t from = begin[l + 1] - cycleRows;
            OscillationRecord rec;
            rec.level = levels[l] * sigmaF;
            rec.stress = std::span<const double>(rows["sigma"]).subspan(from, cycleRows);
            rec.strain = std::span<const double>(rows["eps"]).subspan(from, cycleRows);
            records.push_back(rec);
        }
        std::vector<LoopModulus> moduli;
        try {
            moduli = damage.addSample(records, sigmaF);
        } catch (const InputError& e) {
            throw InputError(f.path() + ": " + s.path + ": damage: " + e.what());
        }
        r.samples.push_back(s.index);
        r.sigmaF.push_back(sigmaF);
        if (r.levelFractions.empty()) r.levelFractions = levels;
        std::vector<double> g, lv;
        for (const auto& m : moduli) g.push_back(m.modulus), lv.push_back(m.level);
        r.g.push_back(g);
        r.sigmaLevel.push_back(lv);
        // The run's own G per level, in level order as the library's.
        std::vector<std::size_t> idx(levels.size());
        std::iota(idx.begin(), idx.end(), 0);
        std::sort(idx.begin(), idx.end(),
                  [&](std::size_t a, std::size_t b) { return levels[a] < levels[b]; });
        std::vector<double> gr;
        for (std::size_t i : idx) gr.push_back(i < gRun.size() ? gRun[i] : kNaN);
        r.gRun.push_back(gr);
    }
    if (r.samples.empty()) return;
    std::sort(r.levelFractions.begin(), r.levelFractions.end());
    r.curve = damage.curve();
    r.present = true;
}

// ---- writing ---------------------------------------------------------------------------

void writeMeanErr(Hdf5File& out, const std::string& g, const std::string& name,
                  const MeanStdErr& m) {
    out.writeDoubleAttribute(g, name, m.mean);
    out.writeDoubleAttribute(g, name + "_err", m.stdErr);
}

void writePowerLaw(Hdf5File& out, const std::string& g, const PowerLawFit& p) {
    out.createGroups(g);
    out.writeDoubleAttribute(g, "amplitude", p.amplitude);
    out.writeDoubleAttribute(g, "exponent", p.exponent);
    out.writeDoubleAttribute(g, "exponent_err", p.exponentStdErr);
    out.writeDoubleAttribute(g, "exponent_low95", p.exponentLow95);
    out.writeDoubleAttribute(g, "exponent_high95", p.exponentHigh95);
    out.writeDoubleAttribute(g, "r2_log", p.rSquaredLog);
    out.writeDoubleAttribute(g, "rms_log_residual", p.rmsLogResidual);
    out.writeInt64Attribute(g, "points", static_cast<std::int64_t>(p.points));
}

template <class T, class F>
std::vector<double> column(const std::vector<T>& v, F get) {
    std::vector<double> out;
    out.reserve(v.size());
    for (const auto& x : v) out.push_back(static_cast<double>(get(x)));
    return out;
}

void writeLoad(Hdf5File& out, const std::string& g, const LoadResult& r) {
    out.createGroups(g);
    out.writeInt64Attribute(g, "count", static_cast<std::int64_t>(r.summary.count));
    writeMeanErr(out, g, "sigma_f", r.summary.sigmaF);
    writeMeanErr(out, g, "eps_f", r.summary.epsF);
    writeMeanErr(out, g, "eps_v_f", r.summary.epsVolumetricF);
    writeMeanErr(out, g, "steady_sigma", r.summary.steadySigma);
    writeMeanErr(out, g, "steady_eps_v", r.summary.steadyEpsVolumetric);
    writeMeanErr(out, g, "drop", r.summary.drop);
    out.writeDoubleArray(g + "/sample", column(r.samples, [](std::int64_t k) { return k; }));
    out.writeDoubleArray(g + "/sigma_f",
                         column(r.peaks, [](const LoadCurvePeak& p) { return p.sigmaF; }));
    out.writeDoubleArray(g + "/eps_f",
                         column(r.peaks, [](const LoadCurvePeak& p) { return p.epsF; }));
    out.writeDoubleArray(g + "/eps_v_f",
                         column(r.peaks, [](const LoadCurvePeak& p) { return p.epsVolumetricF; }));
    out.writeDoubleArray(g + "/steady_sigma",
                         column(r.peaks, [](const LoadCurvePeak& p) { return p.steadySigma; }));
    out.writeDoubleArray(g + "/steady_eps_v", column(r.peaks, [](const LoadCurvePeak& p) {
                             return p.steadyEpsVolumetric;
                         }));
    out.writeDoubleArray(g + "/drop",
                         column(r.peaks, [](const LoadCurvePeak& p) { return p.drop; }));
    const std::string sg = g + "/stress_controlled";
    out.createGroups(sg);
    out.writeInt64Attribute(sg, "count", static_cast<std::int64_t>(r.stressSamples.size()));
    writeMeanErr(out, sg, "sigma_f", meanStdErr(r.stressSigmaF));
    writeMeanErr(out, sg, "eps_f", meanStdErr(r.stressEpsF));
    out.writeDoubleArray(sg + "/sample", column(r.stressSamples, [](std::int64_t k) { return k; }));
    out.writeDoubleArray(sg + "/sigma_f", r.stressSigmaF);
    out.writeDoubleArray(sg + "/eps_f", r.stressEpsF);
    out.writeDoubleArray(sg + "/failed", r.stressFailed);
}

void writeStrain(Hdf5File& out, const Hdf5File& in, const std::string& g, const PointEntry& pt,
                 const StrainResult& r, const AnalyzeOptions& o) {
    out.createGroups(g);
    out.writeInt64Attribute(g, "drops_recorded", static_cast<std::int64_t>(r.dropsRecorded));
    out.writeInt64Attribute(g, "drops_used", static_cast<std::int64_t>(r.used));
    std::int64_t post = 0;
    for (const auto& d : r.drops) post += d.postPeak ? 1 : 0;
    out.writeInt64Attribute(g, "drops_post_peak", post);
    out.writeInt64Attribute(g, "all_drops", o.allDrops ? 1 : 0);
    out.writeDoubleAttribute(g, "yield_fraction", o.yieldFraction);
    out.writeDoubleAttribute(g, "width", o.width);
    out.writeInt64Attribute(g, "nx", r.nx);
    out.writeInt64Attribute(g, "ny", r.ny);
    out.writeDoubleAttribute(g, "lx", r.lx);
    out.writeDoubleAttribute(g, "ly", r.ly);
    const auto& d = r.drops;
    out.writeDoubleArray(g + "/sample",
                         column(d, [&](const DropEntry& e) { return pt.samples[e.sample].index; }));
    out.writeDoubleArray(g + "/drop", column(d, [](const DropEntry& e) { return e.drop; }));
    out.writeDoubleArray(g + "/eps_start",
                         column(d, [](const DropEntry& e) { return e.epsStart; }));
    out.writeDoubleArray(g + "/eps_end", column(d, [](const DropEntry& e) { return e.epsEnd; }));
    out.writeDoubleArray(g + "/sigma_start",
                         column(d, [](const DropEntry& e) { return e.sigmaStart; }));
    out.writeDoubleArray(g + "/sigma_end",
                         column(d, [](const DropEntry& e) { return e.sigmaEnd; }));
    out.writeDoubleArray(g + "/post_peak",
                         column(d, [](const DropEntry& e) { return e.postPeak ? 1 : 0; }));
    out.writeDoubleArray(g + "/used", column(d, [](const DropEntry& e) { return e.used ? 1 : 0; }));
    out.writeDoubleArray(g + "/shear_mean",
                         column(d, [](const DropEntry& e) { return e.shearMean; }));
    out.writeDoubleArray(g + "/shear_sd",
                         column(d, [](const DropEntry& e) { return e.shearStdDev; }));
    for (const auto& [name, j] :
         {std::pair<const char*, std::size_t>{"typical", r.typical}, {"largest", r.largest}}) {
        const std::string tg = g + "/" + name;
        const DropEntry& e = r.drops[r.fieldDrop[j]];
        out.createGroups(tg);
        out.writeDoubleMatrix(tg + "/shear", toDouble(r.fields[j]), static_cast<std::size_t>(r.ny),
                              static_cast<std::size_t>(r.nx));
        out.writeStringAttribute(tg, "drop_path", e.path);
        out.writeInt64Attribute(tg, "sample", pt.samples[e.sample].index);
        out.writeInt64Attribute(tg, "drop", e.drop);
        out.writeDoubleAttribute(tg, "eps_start", e.epsStart);
        out.writeDoubleAttribute(tg, "sigma_start", e.sigmaStart);
        out.writeDoubleAttribute(tg, "sigma_end", e.sigmaEnd);
        // The snapshot itself, so figures can draw displacements from /analysis alone.
        out.copyFrom(in, e.path, tg + "/snapshot");
        out.copyFrom(in, pt.samples[e.sample].path + "/final/radius", tg + "/radius");
    }
}

void writeCorrelation(Hdf5File& out, const std::string& g, const PointEntry& pt,
                      const CorrelationResult& r) {
    out.createGroups(g);
    out.writeInt64Attribute(g, "fields", static_cast<std::int64_t>(r.fields));
    out.writeInt64Attribute(g, "samples", static_cast<std::int64_t>(r.samples));
    out.writeDoubleAttribute(g, "r_min", r.rMin);
    out.writeDoubleAttribute(g, "r_max", r.rMax);
    out.writeDoubleMatrix(g + "/map", r.map.values, static_cast<std::size_t>(r.map.ny),
                          static_cast<std::size_t>(r.map.nx));
    out.writeDoubleAttribute(g + "/map", "hx", r.map.hx);
    out.writeDoubleAttribute(g + "/map", "hy", r.map.hy);
    out.writeInt64Attribute(g + "/map", "nx", r.map.nx);
    out.writeInt64Attribute(g + "/map", "ny", r.map.ny);
    // Radial cuts: one row per angle (all cuts share r).
    const std::string rg = g + "/radial";
    out.createGroups(rg);
    out.writeDoubleArray(rg + "/theta",
                         column(r.cuts, [](const RadialProfile& c) { return c.thetaDeg; }));
    if (!r.cuts.empty()) {
        out.writeDoubleArray(rg + "/r", r.cuts.front().r);
        std::vector<double> c;
        std::size_t cols = r.cuts.front().r.size();
        for (const auto& cut : r.cuts) {
            std::vector<double> row = cut.c;
            row.resize(cols, kNaN);
            c.insert(c.end(), row.begin(), row.end());
        }
        out.writeDoubleMatrix(rg + "/c", c, r.cuts.size(), cols);
    }
    const std::string ag = g + "/angular";
    out.createGroups(ag);
    out.writeDoubleAttribute(ag, "r_min", r.angular.rMin);
    out.writeDoubleAttribute(ag, "r_max", r.angular.rMax);
    out.writeDoubleArray(ag + "/theta", r.angular.thetaDeg);
    out.writeDoubleArray(ag + "/c", r.angular.c);
    const TwoPeakFit& p = r.shape.peaks;
    const std::string pg = g + "/peaks";
    out.createGroups(pg);
    out.writeInt64Attribute(pg, "converged", r.shape.peaksOk ? 1 : 0);
    out.writeDoubleAttribute(pg, "baseline", p.baseline);
    out.writeDoubleAttribute(pg, "theta_peak1", p.thetaPeak1Deg);
    out.writeDoubleAttribute(pg, "theta_peak2", p.thetaPeak2Deg);
    out.writeDoubleAttribute(pg, "theta_peak1_err", p.thetaPeak1StdErr);
    out.writeDoubleAttribute(pg, "theta_peak2_err", p.thetaPeak2StdErr);
    out.writeDoubleAttribute(pg, "theta_peak1_jackknife_err", r.peak1JackErr);
    out.writeDoubleAttribute(pg, "theta_peak2_jackknife_err", r.peak2JackErr);
    out.writeDoubleAttribute(pg, "amplitude1", p.amplitude1);
    out.writeDoubleAttribute(pg, "amplitude2", p.amplitude2);
    out.writeDoubleAttribute(pg, "width1", p.width1Deg);
    out.writeDoubleAttribute(pg, "width2", p.width2Deg);
    out.writeDoubleAttribute(pg, "rms_residual", p.rmsResidual);
    const Cos4Fit& c4 = r.shape.cos4;
    const std::string cg = g + "/cos4";
    out.createGroups(cg);
    out.writeDoubleAttribute(cg, "mean", c4.mean);
    out.writeDoubleAttribute(cg, "amplitude", c4.amplitude);
    out.writeDoubleAttribute(cg, "amplitude_err", c4.amplitudeStdErr);
    out.writeDoubleAttribute(cg, "amplitude_jackknife_err", r.cos4JackErr);
    out.writeDoubleAttribute(cg, "sin_amplitude", c4.sinAmplitude);
    out.writeDoubleAttribute(cg, "sin_amplitude_err", c4.sinAmplitudeStdErr);
    out.writeDoubleAttribute(cg, "r2", c4.rSquared);
    if (r.mohrOk) {
        const std::string mg = g + "/mohr_coulomb";
        out.createGroups(mg);
        out.writeDoubleAttribute(mg, "mu", r.mohr.mu);
        out.writeDoubleAttribute(mg, "phi", r.mohr.phiDeg);
        out.writeDoubleAttribute(mg, "theta_mc_low", r.mohr.thetaLowDeg);
        out.writeDoubleAttribute(mg, "theta_mc_high", r.mohr.thetaHighDeg);
        out.writeDoubleAttribute(mg, "theta_peak1", r.mohr.thetaPeak1Deg);
        out.writeDoubleAttribute(mg, "theta_peak2", r.mohr.thetaPeak2Deg);
        out.writeDoubleAttribute(mg, "deviation1", r.mohr.deviation1Deg);
        out.writeDoubleAttribute(mg, "deviation2", r.mohr.deviation2Deg);
    }
    (void)pt;
    // Power-law exponents along each fitted direction, as parallel arrays.
    const std::string fg = g + "/fits";
    out.createGroups(fg);
    out.writeDoubleAttribute(fg, "r_min", r.rMin);
    out.writeDoubleAttribute(fg, "r_max", r.rMax);
    out.writeDoubleArray(fg + "/theta", r.fitTheta);
    out.writeDoubleArray(fg + "/is_peak", column(r.fitIsPeak, [](int v) { return v; }));
    std::vector<double> nu, nuErr, nuLo, nuHi, r2, amp, bMean, bSd, bLo, bHi, jack;
    for (std::size_t a = 0; a < r.fits.size(); ++a) {
        const bool ok = r.fitOk[a] != 0, bok = r.bootOk[a] != 0;
        nu.push_back(ok ? r.fits[a].exponent : kNaN);
        nuErr.push_back(ok ? r.fits[a].exponentStdErr : kNaN);
        nuLo.push_back(ok ? r.fits[a].exponentLow95 : kNaN);
        nuHi.push_back(ok ? r.fits[a].exponentHigh95 : kNaN);
        r2.push_back(ok ? r.fits[a].rSquaredLog : kNaN);
        amp.push_back(ok ? r.fits[a].amplitude : kNaN);
        bMean.push_back(bok ? r.boots[a].exponentMean : kNaN);
        bSd.push_back(bok ? r.boots[a].exponentStdDev : kNaN);
        bLo.push_back(bok ? r.boots[a].exponentLow95 : kNaN);
        bHi.push_back(bok ? r.boots[a].exponentHigh95 : kNaN);
        jack.push_back(r.nuJackErr[a]);
    }
    out.writeDoubleArray(fg + "/nu", nu);
    out.writeDoubleArray(fg + "/nu_err", nuErr);
    out.writeDoubleArray(fg + "/nu_low95", nuLo);
    out.writeDoubleArray(fg + "/nu_high95", nuHi);
    out.writeDoubleArray(fg + "/r2_log", r2);
    out.writeDoubleArray(fg + "/amplitude", amp);
    out.writeDoubleArray(fg + "/bootstrap_mean", bMean);
    out.writeDoubleArray(fg + "/bootstrap_sd", bSd);
    out.writeDoubleArray(fg + "/bootstrap_low95", bLo);
    out.writeDoubleArray(fg + "/bootstrap_high95", bHi);
    out.writeDoubleArray(fg + "/jackknife_err", jack);
}

void writeBins(Hdf5File& out, const std::string& g, const std::vector<AvalancheBin>& bins) {
    out.createGroups(g);
    out.writeDoubleArray(g + "/delta_low",
                         column(bins, [](const AvalancheBin& b) { return b.deltaLow; }));
    out.writeDoubleArray(g + "/delta_high",
                         column(bins, [](const AvalancheBin& b) { return b.deltaHigh; }));
    out.writeDoubleArray(g + "/delta_mid",
                         column(bins, [](const AvalancheBin& b) { return b.deltaMid; }));
    out.writeDoubleArray(g + "/delta_mean",
                         column(bins, [](const AvalancheBin& b) { return b.deltaMean; }));
    out.writeDoubleArray(g + "/count", column(bins, [](const AvalancheBin& b) { return b.count; }));
    out.writeDoubleArray(g + "/mean_size",
                         column(bins, [](const AvalancheBin& b) { return b.meanSize; }));
    out.writeDoubleArray(g + "/mean_size_err",
                         column(bins, [](const AvalancheBin& b) { return b.meanSizeStdErr; }));
    out.writeDoubleArray(g + "/max_size",
                         column(bins, [](const AvalancheBin& b) { return b.maxSize; }));
}

void writeAvalanches(Hdf5File& out, const std::string& g, const AvalancheResult& r,
                     const AnalyzeOptions& o) {
    out.createGroups(g);
    out.writeInt64Attribute(g, "series", static_cast<std::int64_t>(r.seriesSample.size()));
    out.writeInt64Attribute(g, "avalanches", static_cast<std::int64_t>(r.list.size()));
    out.writeDoubleAttribute(g, "mad_factor", o.madFactor);
    out.writeDoubleAttribute(g, "fit_delta_min", o.fitDeltaMin);
    out.writeDoubleAttribute(g, "fit_delta_max", o.fitDeltaMax);
    writeMeanErr(out, g, "sigma_f", meanStdErr(r.seriesSigmaF));
    const std::string sg = g + "/series_info";
    out.createGroups(sg);
    out.writeDoubleArray(sg + "/sample", column(r.seriesSample, [](std::int64_t k) { return k; }));
    out.writeDoubleArray(sg + "/sigma_f", r.seriesSigmaF);
    out.writeDoubleArray(sg + "/baseline", r.seriesBaseline);
    out.writeDoubleArray(sg + "/threshold", r.seriesThreshold);
    out.writeDoubleArray(sg + "/stress_step", r.seriesStep);
    const std::string lg = g + "/list";
    out.createGroups(lg);
    out.writeDoubleArray(lg + "/sample", column(r.list, [&](const Avalanche& a) {
                             return r.seriesSample[a.series];
                         }));
    out.writeDoubleArray(lg + "/sigma_onset",
                         column(r.list, [](const Avalanche& a) { return a.sigmaOnset; }));
    out.writeDoubleArray(lg + "/sigma_f", column(r.list, [&](const Avalanche& a) {
                             return r.seriesSigmaF[a.series];
                         }));
    out.writeDoubleArray(lg + "/duration",
                         column(r.list, [](const Avalanche& a) { return a.duration; }));
    out.writeDoubleArray(lg + "/size", column(r.list, [](const Avalanche& a) { return a.size; }));
    out.writeDoubleArray(lg + "/delta", column(r.list, [](const Avalanche& a) { return a.delta; }));
    out.writeDoubleArray(lg + "/intervals",
                         column(r.list, [](const Avalanche& a) { return a.intervals; }));
    writeBins(out, g + "/bins", r.bins);
    writeBins(out, g + "/uniform_bins", r.uniformBins);
    const std::string eg = g + "/fit_exponential";
    out.createGroups(eg);
    out.writeInt64Attribute(eg, "ok", r.expOk ? 1 : 0);
    if (r.expOk) {
        out.writeDoubleAttribute(eg, "amplitude", r.expFit.amplitude);
        out.writeDoubleAttribute(eg, "amplitude_err", r.expFit.amplitudeStdErr);
        out.writeDoubleAttribute(eg, "delta_star", r.expFit.deltaStar);
        out.writeDoubleAttribute(eg, "delta_star_err", r.expFit.deltaStarStdErr);
        out.writeDoubleAttribute(eg, "r2_log", r.expFit.rSquaredLog);
        out.writeDoubleAttribute(eg, "rms_log_residual", r.expFit.rmsLogResidual);
        out.writeInt64Attribute(eg, "points", static_cast<std::int64_t>(r.expFit.points));
    } else {
        out.writeStringAttribute(eg, "error", r.expError);
    }
    const std::string pg = g + "/fit_power_law";
    if (r.powOk) {
        writePowerLaw(out, pg, r.powFit);
        out.writeInt64Attribute(pg, "ok", 1);
    } else {
        out.createGroups(pg);
        out.writeInt64Attribute(pg, "ok", 0);
        out.writeStringAttribute(pg, "error", r.powError);
    }
}

void writeDamage(Hdf5File& out, const std::string& g, const DamageResult& r,
                 const AnalyzeOptions& o) {
    out.createGroups(g);
    out.writeInt64Attribute(g, "samples", static_cast<std::int64_t>(r.curve.samples));
    out.writeDoubleAttribute(g, "g0", r.curve.g0);
    out.writeDoubleAttribute(g, "g0_err", r.curve.g0StdErr);
    out.writeInt64Attribute(g, "g0_levels", static_cast<std::int64_t>(o.g0Levels));
    writeMeanErr(out, g, "sigma_f", meanStdErr(r.sigmaF));
    const auto& L = r.curve.levels;
    out.writeDoubleArray(g + "/level", r.levelFractions);
    out.writeDoubleArray(g + "/sigma", column(L, [](const DamageLevel& l) { return l.sigma; }));
    out.writeDoubleArray(g + "/sigma_err",
                         column(L, [](const DamageLevel& l) { return l.sigmaStdErr; }));
    out.writeDoubleArray(g + "/delta", column(L, [](const DamageLevel& l) { return l.delta; }));
    out.writeDoubleArray(g + "/delta_err",
                         column(L, [](const DamageLevel& l) { return l.deltaStdErr; }));
    out.writeDoubleArray(g + "/G", column(L, [](const DamageLevel& l) { return l.modulus; }));
    out.writeDoubleArray(g + "/G_err",
                         column(L, [](const DamageLevel& l) { return l.modulusStdErr; }));
    out.writeDoubleArray(g + "/D", column(L, [](const DamageLevel& l) { return l.damage; }));
    out.writeDoubleArray(g + "/D_err",
                         column(L, [](const DamageLevel& l) { return l.damageStdErr; }));
    out.writeDoubleArray(g + "/count", column(L, [](const DamageLevel& l) { return l.samples; }));
    out.writeDoubleArray(g + "/sample", column(r.samples, [](std::int64_t k) { return k; }));
    out.writeDoubleArray(g + "/sample_sigma_f", r.sigmaF);
    const std::size_t levels = r.g.empty() ? 0 : r.g.front().size();
    std::vector<double> g2, gr2, s2;
    for (std::size_t i = 0; i < r.g.size(); ++i) {
        g2.insert(g2.end(), r.g[i].begin(), r.g[i].end());
        gr2.insert(gr2.end(), r.gRun[i].begin(), r.gRun[i].end());
        s2.insert(s2.end(), r.sigmaLevel[i].begin(), r.sigmaLevel[i].end());
    }
    out.writeDoubleMatrix(g + "/sample_G", g2, r.g.size(), levels);
    out.writeDoubleMatrix(g + "/sample_G_run", gr2, r.g.size(), levels);
    out.writeDoubleMatrix(g + "/sample_sigma", s2, r.g.size(), levels);
}

// Copies a scalar attribute whatever its type (string, int64 or double).
void copyAttribute(Hdf5File& out, const Hdf5File& in, const std::string& path,
                   const std::string& name) {
    try {
        out.writeStringAttribute(path, name, in.readStringAttribute(path, name));
        return;
    } catch (const InputError&) {
    }
    try {
        out.writeInt64Attribute(path, name, in.readInt64Attribute(path, name));
        return;
    } catch (const InputError&) {
    }
    out.writeDoubleAttribute(path, name, in.readDoubleAttribute(path, name));
}

std::string utcNow() {
    const std::time_t t = std::time(nullptr);
    std::tm tm{};
    gmtime_r(&t, &tm);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
    return buf;
}

std::string describeOptions(const AnalyzeOptions& o, const std::set<std::string>& kinds) {
    std::ostringstream s;
    s << "what=";
    bool first = true;
    for (const auto& k : kinds) s << (first ? "" : ",") << k, first = false;
    s << " width=" << o.width << " r_min=" << o.rMin << " r_max=" << o.rMax
      << " angles=" << o.angles << " fit_points=" << o.fitPoints << " bootstrap=" << o.bootstrap
      << " all_drops=" << o.allDrops << " yield_fraction=" << o.yieldFraction
      << " mad_factor=" << o.madFactor << " delta_bins=" << o.deltaBins
      << " delta_low=" << o.deltaLow << " fit_delta=[" << o.fitDeltaMin << "," << o.fitDeltaMax
      << "] g0_levels=" << o.g0Levels;
    return s.str();
}

// Writes the whole new file to `tmp`; the caller renames it over the run file.
void writeResultFile(const std::string& tmp, const Hdf5File& in,
                     const std::vector<PointResult>& results, const std::set<std::string>& kinds,
                     const AnalyzeOptions& o) {
    {
        Hdf5File out(tmp, Hdf5File::Mode::CreateTruncate);
        for (const auto& name : in.attributeNames("/")) copyAttribute(out, in, "/", name);
        for (const auto& child : in.children("/"))
            if (child != "analysis") out.copyFrom(in, "/" + child, "/" + child);
        out.createGroups("/analysis/points");
        out.writeStringAttribute("/analysis", "grains_version", grainsVersion());
        out.writeStringAttribute("/analysis", "created", utcNow());
        out.writeStringAttribute("/analysis", "options", describeOptions(o, kinds));
        double wall = 0.0;
        std::int64_t samples = 0;
        for (const auto& r : results)
            wall += r.wallSeconds, samples += static_cast<std::int64_t>(r.point->samples.size());
        out.writeDoubleAttribute("/analysis", "wall_seconds", wall);
        out.writeInt64Attribute("/analysis", "samples", samples);
        out.writeInt64Attribute("/analysis", "points", static_cast<std::int64_t>(results.size()));
        for (const auto& r : results) {
            const PointEntry& pt = *r.point;
            const std::string g = "/analysis/points/" + std::to_string(pt.index);
            out.createGroups(g);
            out.writeStringAttribute(g, "source", pt.source);
            out.writeDoubleAttribute(g, "mu", pt.mu);
            out.writeDoubleAttribute(g, "p0", pt.p0);
            out.writeInt64Attribute(g, "samples", static_cast<std::int64_t>(pt.samples.size()));
            out.writeDoubleAttribute(g, "wall_seconds", r.wallSeconds);
            std::string notes;
            for (const auto& n : r.notes) notes += (notes.empty() ? "" : "; ") + n;
            out.writeStringAttribute(g, "notes", notes);
            std::set<std::string> written;
            if (kinds.count("load") && r.load.present)
                writeLoad(out, g + "/load", r.load), written.insert("load");
            if (kinds.count("strain") && r.strain.present)
                writeStrain(out, in, g + "/strain", pt, r.strain, o), written.insert("strain");
            if (kinds.count("correlation") && r.correlation.present)
                writeCorrelation(out, g + "/correlation", pt, r.correlation),
                    written.insert("correlation");
            if (kinds.count("avalanches") && r.avalanches.present)
                writeAvalanches(out, g + "/avalanches", r.avalanches, o),
                    written.insert("avalanches");
            if (kinds.count("damage") && r.damage.present)
                writeDamage(out, g + "/damage", r.damage, o), written.insert("damage");
            // An earlier analysis of what was not recomputed now is kept.
            const std::string old = "/analysis/points/" + std::to_string(pt.index);
            if (in.exists(old))
                for (const auto& child : in.children(old))
                    if (!written.count(child) && !kinds.count(child))
                        out.copyFrom(in, old + "/" + child, g + "/" + child);
        }
        out.close();
    }
}

// ---- printing --------------------------------------------------------------------------

std::string fmt(const char* format, auto... args) {
    char buf[512];
    std::snprintf(buf, sizeof buf, format, args...);
    return buf;
}

std::string pm(double mean, double err, const char* f = "%.4g") {
    std::string s = fmt(f, mean);
    if (std::isfinite(err)) s += " +- " + fmt("%.2g", err);
    return s;
}

void printSummary(std::ostream& out, const std::string& file,
                  const std::vector<PointResult>& results, const std::set<std::string>& kinds,
                  const AnalyzeOptions& o) {
    out << "grains analyze " << file << '\n';
    for (const auto& r : results) {
        const PointEntry& pt = *r.point;
        out << fmt("point %lld: mu = %g, p0 = %g, %zu samples (%.0f s of simulation)\n",
                   static_cast<long long>(pt.index), pt.mu, pt.p0, pt.samples.size(),
                   r.wallSeconds);
        if (kinds.count("load") && r.load.present) {
            const auto& s = r.load.summary;
            if (s.count > 0)
                out << "  load (" << s.count
                    << " strain-controlled): sigma_f = " << pm(s.sigmaF.mean, s.sigmaF.stdErr)
                    << ", eps_f = " << pm(s.epsF.mean, s.epsF.stdErr)
                    << ", eps_v at peak = " << pm(s.epsVolumetricF.mean, s.epsVolumetricF.stdErr)
                    << ", post-peak drop = " << pm(s.drop.mean, s.drop.stdErr) << '\n';
            if (!r.load.stressSamples.empty()) {
                const MeanStdErr m = meanStdErr(r.load.stressSigmaF);
                out << "  load (" << r.load.stressSamples.size()
                    << " stress-controlled): sigma_f = " << pm(m.mean, m.stdErr) << '\n';
            }
        }
        if (kinds.count("strain") && r.strain.present)
            out << fmt("  strain: %zu of %zu drops used (%s), grid %d x %d, w = %g\n",
                       r.strain.used, r.strain.dropsRecorded, o.allDrops ? "all" : "post-peak",
                       r.strain.nx, r.strain.ny, o.width);
        if (kinds.count("correlation") && r.correlation.present) {
            const auto& c = r.correlation;
            out << fmt("  correlation: %zu fields from %zu samples, r in [%.3g, %.3g]\n", c.fields,
                       c.samples, c.rMin, c.rMax);
            if (c.shape.peaksOk)
                out << "    theta_peak = "
                    << pm(c.shape.peaks.thetaPeak1Deg, c.peak1JackErr, "%.1f") << ", "
                    << pm(c.shape.peaks.thetaPeak2Deg, c.peak2JackErr, "%.1f") << " deg";
            else
                out << "    theta_peak: the two-Gaussian fit did not converge";
            if (c.mohrOk)
                out << fmt(" (Mohr-Coulomb %.1f, %.1f)", c.mohr.thetaLowDeg, c.mohr.thetaHighDeg);
            out << "; -cos4theta amplitude " << pm(c.shape.cos4.amplitude, c.cos4JackErr) << '\n';
            out << "    nu:";
            for (std::size_t a = 0; a < c.fitTheta.size(); ++a) {
                if (!c.fitOk[a]) continue;
                out << fmt(" %.0f: ", c.fitTheta[a])
                    << pm(c.fits[a].exponent,
                          c.bootOk[a] ? c.boots[a].exponentStdDev : c.fits[a].exponentStdErr,
                          "%.2f");
                out << (a + 1 < c.fitTheta.size() ? "," : "");
            }
            out << '\n';
        }
        if (kinds.count("avalanches") && r.avalanches.present) {
            const auto& a = r.avalanches;
            out << fmt("  avalanches: %zu in %zu stress-controlled series", a.list.size(),
                       a.seriesSample.size());
            if (a.expOk)
                out << fmt("; S_max ~ exp(-Delta/Delta*), Delta* = %.3g, R2 %.3f",
                           a.expFit.deltaStar, a.expFit.rSquaredLog);
            if (a.powOk)
                out << fmt("; S_max ~ Delta^-alpha, alpha = %.2f +- %.2f, R2 %.3f",
                           a.powFit.exponent, a.powFit.exponentStdErr, a.powFit.rSquaredLog);
            out << '\n';
        }
        if (kinds.count("damage") && r.damage.present) {
            const auto& d = r.damage;
            out << "  damage (" << d.curve.samples
                << " samples): G0 = " << pm(d.curve.g0, d.curve.g0StdErr) << "; D =";
            for (const auto& l : d.curve.levels)
                out << fmt(" %.2f:", 1.0 - l.delta) << pm(l.damage, l.damageStdErr, "%.3f");
            out << '\n';
        }
        for (const auto& n : r.notes) out << "  skipped: " << n << '\n';
    }
    if (o.write) out << "wrote /analysis to " << file << '\n';
}

std::string num(double v) {
    return fmt("%.10g", v);
}

void printCsv(std::ostream& out, const std::string& table,
              const std::vector<PointResult>& results) {
    const auto head = [&](const char* h) { out << "point,mu,p0," << h << '\n'; };
    const auto lead = [&](const PointEntry& pt) {
        return std::to_string(pt.index) + "," + num(pt.mu) + "," + num(pt.p0) + ",";
    };
    if (table == "load") {
        head("sample,sigma_f,eps_f,eps_v_f,steady_sigma,drop");
        for (const auto& r : results)
            for (std::size_t i = 0; i < r.load.peaks.size(); ++i) {
                const auto& p = r.load.peaks[i];
                out << lead(*r.point) << r.load.samples[i] << ',' << num(p.sigmaF) << ','
                    << num(p.epsF) << ',' << num(p.epsVolumetricF) << ',' << num(p.steadySigma)
                    << ',' << num(p.drop) << '\n';
            }
    } else if (table == "drops") {
        head("sample,drop,eps_start,sigma_start,sigma_end,post_peak,used,shear_mean,shear_sd");
        for (const auto& r : results)
            for (const auto& d : r.strain.drops)
                out << lead(*r.point) << r.point->samples[d.sample].index << ',' << d.drop << ','
                    << num(d.epsStart) << ',' << num(d.sigmaStart) << ',' << num(d.sigmaEnd) << ','
                    << (d.postPeak ? 1 : 0) << ',' << (d.used ? 1 : 0) << ',' << num(d.shearMean)
                    << ',' << num(d.shearStdDev) << '\n';
    } else if (table == "angular") {
        head("theta,C");
        for (const auto& r : results)
            for (std::size_t i = 0; i < r.correlation.angular.thetaDeg.size(); ++i)
                out << lead(*r.point) << num(r.correlation.angular.thetaDeg[i]) << ','
                    << num(r.correlation.angular.c[i]) << '\n';
    } else if (table == "radial") {
        head("theta,r,C");
        for (const auto& r : results)
            for (const auto& cut : r.correlation.cuts)
                for (std::size_t i = 0; i < cut.r.size(); ++i)
                    out << lead(*r.point) << num(cut.thetaDeg) << ',' << num(cut.r[i]) << ','
                        << num(cut.c[i]) << '\n';
    } else if (table == "fits") {
        head("theta,nu,nu_err,bootstrap_sd,bootstrap_low95,bootstrap_high95,jackknife_err,r2_log");
        for (const auto& r : results) {
            const auto& c = r.correlation;
            for (std::size_t a = 0; a < c.fitTheta.size(); ++a) {
                const bool ok = c.fitOk[a] != 0, b = c.bootOk[a] != 0;
                out << lead(*r.point) << num(c.fitTheta[a]) << ','
                    << num(ok ? c.fits[a].exponent : kNaN) << ','
                    << num(ok ? c.fits[a].exponentStdErr : kNaN) << ','
                    << num(b ? c.boots[a].exponentStdDev : kNaN) << ','
                    << num(b ? c.boots[a].exponentLow95 : kNaN) << ','
                    << num(b ? c.boots[a].exponentHigh95 : kNaN) << ',' << num(c.nuJackErr[a])
                    << ',' << num(ok ? c.fits[a].rSquaredLog : kNaN) << '\n';
            }
        }
    } else if (table == "avalanches") {
        head("sample,sigma_onset,sigma_f,duration,size,delta");
        for (const auto& r : results)
            for (const auto& a : r.avalanches.list)
                out << lead(*r.point) << r.avalanches.seriesSample[a.series] << ','
                    << num(a.sigmaOnset) << ',' << num(r.avalanches.seriesSigmaF[a.series]) << ','
                    << num(a.duration) << ',' << num(a.size) << ',' << num(a.delta) << '\n';
    } else if (table == "bins") {
        head("delta_low,delta_high,count,mean_S,mean_S_err,S_max");
        for (const auto& r : results)
            for (const auto& b : r.avalanches.bins)
                out << lead(*r.point) << num(b.deltaLow) << ',' << num(b.deltaHigh) << ','
                    << b.count << ',' << num(b.meanSize) << ',' << num(b.meanSizeStdErr) << ','
                    << num(b.maxSize) << '\n';
    } else if (table == "damage") {
        head("level,sigma,sigma_err,delta,G,G_err,D,D_err,samples");
        for (const auto& r : results) {
            const auto& d = r.damage;
            for (std::size_t i = 0; i < d.curve.levels.size(); ++i) {
                const auto& l = d.curve.levels[i];
                out << lead(*r.point)
                    << num(i < d.levelFractions.size() ? d.levelFractions[i] : kNaN) << ','
                    << num(l.sigma) << ',' << num(l.sigmaStdErr) << ',' << num(l.delta) << ','
                    << num(l.modulus) << ',' << num(l.modulusStdErr) << ',' << num(l.damage) << ','
                    << num(l.damageStdErr) << ',' << l.samples << '\n';
            }
        }
    }
}

std::string csvKind(const std::string& table) {
    static const std::map<std::string, std::string> kind = {
        {"load", "load"},          {"drops", "strain"},     {"angular", "correlation"},
        {"radial", "correlation"}, {"fits", "correlation"}, {"avalanches", "avalanches"},
        {"bins", "avalanches"},    {"damage", "damage"}};
    const auto it = kind.find(table);
    if (it == kind.end())
        throw InputError("analyze: unknown CSV table '" + table +
                         "' (load, drops, angular, radial, fits, avalanches, bins, damage)");
    return it->second;
}

}  // namespace

void analyzeFile(const AnalyzeOptions& o, std::ostream& out) {
    // What to measure.
    std::set<std::string> kinds, named;
    bool all = o.what.empty();
    for (const auto& w : o.what) {
        if (w == "all") {
            all = true;
        } else if (std::find(kKinds.begin(), kKinds.end(), w) != kKinds.end()) {
            named.insert(w);
        } else {
            throw InputError("analyze: unknown measurement '" + w +
                             "' (load, strain, correlation, avalanches, damage or all)");
        }
    }
    std::string table = o.csvWhat;
    if (o.csv && table.empty()) {
        static const std::map<std::string, std::string> defaults = {{"load", "load"},
                                                                    {"strain", "drops"},
                                                                    {"correlation", "angular"},
                                                                    {"avalanches", "bins"},
                                                                    {"damage", "damage"}};
        table = (all || o.what.empty())
                    ? "load"
                    : defaults.at(*std::find_first_of(o.what.begin(), o.what.end(), kKinds.begin(),
                                                      kKinds.end()));
    }
    if (o.csv) named.insert(csvKind(table));
    if (all) kinds.insert(kKinds.begin(), kKinds.end());
    kinds.insert(named.begin(), named.end());
    if (!(o.width > 0.0) || !std::isfinite(o.width))
        throw InputError("analyze: width must be positive");
    if (!(o.yieldFraction > 0.0 && o.yieldFraction <= 1.0))
        throw InputError("analyze: yield fraction must be in (0, 1]");
    if (o.angles < 8) throw InputError("analyze: angles must be at least 8");
    if (o.fitPoints < 3) throw InputError("analyze: fitPoints must be at least 3");

    if (!std::filesystem::exists(o.file)) throw InputError(o.file + ": no such file");
    std::vector<PointResult> results;
    {
        Hdf5File in(o.file, Hdf5File::Mode::ReadOnly);
        const RunFile run = openRunFile(in);
        const bool needPeaks =
            kinds.count("load") || kinds.count("strain") || kinds.count("correlation");
        const bool needStrain = kinds.count("strain") || kinds.count("correlation");
        std::map<std::string, bool> found;
        std::size_t dropsRecorded = 0, dropsPostPeak = 0;
        bool anyStrainProtocol = false;
        results.resize(run.points.size());
        for (std::size_t p = 0; p < run.points.size(); ++p) {
            const PointEntry& pt = run.points[p];
            PointResult& r = results[p];
            r.point = &pt;
            for (const auto& s : pt.samples) {
                r.wallSeconds += s.wallSeconds;
                if (firstProtocol(s, "biaxial_strain")) anyStrainProtocol = true;
            }
            std::map<std::size_t, double> epsF;
            if (needPeaks) measureLoad(in, pt, o, r.load, epsF);
            if (needStrain) {
                measureStrain(in, pt, o, epsF, r.strain);
                dropsRecorded += r.strain.dropsRecorded;
                for (const auto& d : r.strain.drops) dropsPostPeak += d.postPeak ? 1 : 0;
            }
            if (kinds.count("correlation")) measureCorrelation(pt, o, r.strain, r.correlation);
            if (kinds.count("avalanches")) measureAvalanches(in, pt, o, r.avalanches);
            if (kinds.count("damage")) measureDamage(in, run, pt, o, r.damage);
            found["load"] = found["load"] || r.load.present;
            found["strain"] = found["strain"] || r.strain.present;
            found["correlation"] = found["correlation"] || r.correlation.present;
            found["avalanches"] = found["avalanches"] || r.avalanches.present;
            found["damage"] = found["damage"] || r.damage.present;
            if (kinds.count("load") && !r.load.present)
                r.notes.push_back("load: no biaxial_strain or biaxial_stress protocol");
            if (needStrain && !r.strain.present)
                r.notes.push_back(r.strain.dropsRecorded == 0 ? "strain: no drops recorded"
                                                              : "strain: no post-peak drops");
            if (kinds.count("avalanches") && !r.avalanches.present)
                r.notes.push_back("avalanches: no biaxial_stress series");
            if (kinds.count("damage") && !r.damage.present)
                r.notes.push_back("damage: no oscillate protocol");
        }
        // A measurement asked for by name must find its data somewhere.
        const std::string& f = o.file;
        for (const auto& k : named) {
            if (found[k]) continue;
            if (k == "load")
                throw InputError(
                    f + ": no load curves: run a biaxial_strain (or biaxial_stress) protocol");
            if (k == "strain" || k == "correlation") {
                if (dropsRecorded == 0)
                    throw InputError(
                        f + ": no drops recorded: run biaxial_strain with drop_threshold > 0" +
                        std::string(
                            anyStrainProtocol ? "" : " (the file has no biaxial_strain protocol)"));
                if (dropsPostPeak == 0 && !o.allDrops)
                    throw InputError(f + ": no post-peak drops (eps_start > eps_f) among the " +
                                     std::to_string(dropsRecorded) +
                                     " recorded: strain further past the peak, or use all drops");
                throw InputError(
                    f + ": no usable drop strain fields (every field had degenerate nodes)");
            }
            if (k == "avalanches")
                throw InputError(f +
                                 ": no stress-controlled series: run a biaxial_stress protocol");
            if (k == "damage")
                throw InputError(f + ": no oscillation results: run an oscillate protocol");
        }
        bool anything = false;
        for (const auto& k : kinds) anything = anything || found[k];
        if (!anything)
            throw InputError(
                f + ": nothing to analyse (no load curves, drops, stress ramps or oscillations)");

        if (o.write) {
            AtomicFile atomic(o.file);
            writeResultFile(atomic.temporaryPath(), in, results, kinds, o);
            in.close();
            atomic.commit();
        }
        if (o.csv)
            printCsv(out, table, results);
        else
            printSummary(out, o.file, results, kinds, o);
    }
}

}  // namespace grains
