#include "protocols/cli/Explain.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>

#include "core/EffectSelection.hpp"
#include "core/Error.hpp"
#include "core/SceneSetup.hpp"

namespace grains {

namespace {

namespace fs = std::filesystem;

// One row of the study table: a setting, its cost and its paired errors.
struct StudyRow {
    std::string id, sweep, key, ref, effects;
    std::optional<double> number;  // the setting's value when it is a number
    std::string text;              // ... when it is a string; "true"/"false" for a bool
    bool isDefault = false, isRef = false;
    double mu = -1.0;  // rotation rows only
    double n = 0, samples = 0, strain = 0, seconds = 0, steps = 0, nsPerParticleStep = 0;
    double sigmaBias = 0, sigmaSem = 0, epsBias = 0, epsSem = 0, epsVBias = 0, epsVSem = 0;
    double l2 = 0, l2Sem = 0;
};

struct StudyTable {
    std::string path, date;
    double n = 0, samples = 0, rate = 0, strain = 0, p0 = 0;
    std::vector<StudyRow> rows;
};

std::string fmt(const char* f, double x) {
    char buf[64];
    std::snprintf(buf, sizeof buf, f, x);
    return buf;
}

StudyTable readTable(const std::string& path) {
    toml::table doc;
    try {
        doc = toml::parse_file(path);
    } catch (const toml::parse_error& e) {
        throw InputError(path + ": not a readable accuracy table: " + std::string(e.description()));
    }
    StudyTable t;
    t.path = path;
    const auto* study = doc["study"].as_table();
    const auto* settings = doc["setting"].as_array();
    if (study == nullptr || settings == nullptr)
        throw InputError(path + ": not an accuracy table (needs [study] and [[setting]])");
    auto num = [&](const toml::node_view<const toml::node>& v, const std::string& what) {
        if (auto d = v.value<double>()) return *d;
        throw InputError(path + ": accuracy table lacks the number " + what);
    };
    const toml::node_view<const toml::node> s{study};
    t.n = num(s["n"], "study.n");
    t.samples = num(s["samples"], "study.samples");
    t.rate = num(s["rate"], "study.rate");
    t.strain = num(s["strain"], "study.strain");
    t.p0 = num(s["p0"], "study.p0");
    t.date = s["date"].value_or(std::string("?"));
    for (const auto& node : *settings) {
        const auto* row = node.as_table();
        if (row == nullptr) throw InputError(path + ": a [[setting]] is not a table");
        const toml::node_view<const toml::node> r{row};
        StudyRow x;
        x.id = r["id"].value_or(std::string());
        x.sweep = r["sweep"].value_or(std::string());
        x.key = r["key"].value_or(std::string());
        x.ref = r["ref"].value_or(std::string());
        x.effects = r["effects"].value_or(std::string());
        if (auto d = r["value"].value<double>())
            x.number = *d;
        else if (auto b = r["value"].value<bool>())
            x.text = *b ? "true" : "false";
        else
            x.text = r["value"].value_or(std::string());
        x.isDefault = r["default"].value_or(false);
        x.isRef = r["is_ref"].value_or(false);
        x.mu = r["mu"].value_or(-1.0);
        const std::string w = "setting " + x.id + ": ";
        x.n = num(r["n"], w + "n");
        x.samples = num(r["samples"], w + "samples");
        x.strain = num(r["strain"], w + "strain");
        x.seconds = num(r["seconds_per_sample"], w + "seconds_per_sample");
        x.steps = num(r["steps_per_sample"], w + "steps_per_sample");
        x.nsPerParticleStep = num(r["ns_per_particle_step"], w + "ns_per_particle_step");
        x.sigmaBias = num(r["sigma_f_bias"], w + "sigma_f_bias");
        x.sigmaSem = r["sigma_f_bias_sem"].value_or(0.0);
        x.epsBias = num(r["eps_f_bias"], w + "eps_f_bias");
        x.epsSem = r["eps_f_bias_sem"].value_or(0.0);
        x.epsVBias = num(r["eps_v_bias"], w + "eps_v_bias");
        x.epsVSem = r["eps_v_bias_sem"].value_or(0.0);
        x.l2 = num(r["l2"], w + "l2");
        x.l2Sem = r["l2_sem"].value_or(0.0);
        t.rows.push_back(std::move(x));
    }
    return t;
}

const StudyRow* defaultRow(const StudyTable& t, const std::string& sweep) {
    for (const auto& r : t.rows)
        if (r.sweep == sweep && r.isDefault) return &r;
    return nullptr;
}

// The study row for a numeric value: the exact one, else the nearest in log scale (with a
// note), or nothing with a note when the value is outside the studied range.
const StudyRow* rowFor(const StudyTable& t, const std::string& sweep, double v, std::string& note,
                       double mu = -1.0) {
    const StudyRow* best = nullptr;
    double lo = INFINITY, hi = -INFINITY, bestDist = INFINITY;
    for (const auto& r : t.rows) {
        if (r.sweep != sweep || !r.number || (mu >= 0 && r.mu != mu)) continue;
        const double x = *r.number;
        lo = std::min(lo, x), hi = std::max(hi, x);
        const double d = (x > 0 && v > 0) ? std::fabs(std::log(x / v)) : std::fabs(x - v);
        if (d < bestDist) bestDist = d, best = &r;
    }
    if (best == nullptr) return nullptr;
    if (v < lo * (1 - 1e-9) || v > hi * (1 + 1e-9)) {
        note = "outside the studied range [" + fmt("%g", lo) + ", " + fmt("%g", hi) + "]";
        return nullptr;
    }
    if (*best->number != v) note = "nearest studied value " + fmt("%g", *best->number);
    return best;
}

const StudyRow* rowForText(const StudyTable& t, const std::string& sweep, const std::string& v,
                           double mu = -1.0) {
    for (const auto& r : t.rows)
        if (r.sweep == sweep && r.text == v && (mu < 0 || r.mu == mu)) return &r;
    return nullptr;
}

std::string pm(double m, double s, const char* f) {
    return fmt(f, m) + " +- " + fmt("%.2g", s);
}

void printRow(std::ostream& out, const std::string& what, const std::string& yours,
              const StudyRow* row, const StudyRow* def, const std::string& note) {
    char head[96];
    std::snprintf(head, sizeof head, "  %-22s %-10s ", what.c_str(), yours.c_str());
    out << head;
    if (row == nullptr) {
        out << "not in the study" << (note.empty() ? "" : " (" + note + ")") << "\n";
        return;
    }
    out << "sigma_f " << pm(row->sigmaBias, row->sigmaSem, "%+.2g") << " p0, eps_f "
        << pm(row->epsBias, row->epsSem, "%+.2g") << ", L2 " << fmt("%.2g", row->l2)
        << " p0, eps_v " << pm(row->epsVBias, row->epsVSem, "%+.2g") << "; cost "
        << fmt("%.0f", row->nsPerParticleStep) << " ns/particle-step";
    if (def != nullptr && def->seconds > 0)
        out << ", " << fmt("%.2f", row->seconds / def->seconds) << "x the default's time";
    out << " [against " << row->ref << (row->isRef ? ": the reference itself" : "") << "]";
    if (!note.empty()) out << " (" << note << ")";
    out << "\n";
}

}  // namespace

std::vector<std::string> accuracyTableCandidates(const std::string& exe) {
    std::vector<std::string> c;
    if (const char* env = std::getenv("GRAINS_ACCURACY_TABLE"); env && *env) c.push_back(env);
    std::error_code ec;
    fs::path self = fs::canonical(exe.empty() ? fs::path("/proc/self/exe") : fs::path(exe), ec);
    if (ec) self = fs::canonical("/proc/self/exe", ec);
    if (!ec) {
        const fs::path dir = self.parent_path();
        c.push_back((dir.parent_path().parent_path() / "results/accuracy/study.toml").string());
        c.push_back((dir.parent_path() / "share/grains/accuracy/study.toml").string());
    }
    c.push_back("results/accuracy/study.toml");
    return c;
}

void explainScene(const SceneConfig& scene, const std::string& sceneName,
                  const std::vector<std::string>& tableCandidates, std::ostream& out) {
    const EffectSet effects = selectEffects(scene.contact, scene.drag, scene.effects);
    const double bound = stableTimeStep(scene);
    const double n =
        scene.system.lammpsData.empty()
            ? static_cast<double>(scene.system.n)
            : static_cast<double>(readLammpsData(scene.system.lammpsData).atoms.size());
    out << "grains run --explain: " << sceneName << "\n";
    out << "  N = " << fmt("%.0f", n) << "; effects " << describe(effects)
        << " (the kernels are compiled for exactly this set; compress runs "
        << describe(withoutFriction(effects)) << ")\n";
    out << "  dt = " << fmt("%g", scene.run.dt) << ": stability bound " << fmt("%.4g", bound)
        << " of the stiffest contact (dt is " << fmt("%.1f", 100.0 * scene.run.dt / bound)
        << "% of it)\n";
    out << "  kernel " << scene.run.kernel << ", precision " << scene.run.precision << ", skin "
        << fmt("%g", scene.run.skin) << ", sort_every " << scene.run.sortEvery << "\n";

    std::optional<StudyTable> table;
    for (const auto& c : tableCandidates) {
        std::error_code ec;
        if (fs::is_regular_file(c, ec)) {
            table = readTable(c);
            break;
        }
    }
    // Steps of a strain-controlled test: the study measured steps * rate * dt / strain.
    double stepFactor = 0, nsPerStep = 0;
    if (table)
        if (const StudyRow* d = defaultRow(*table, "dt")) {
            stepFactor = d->steps * table->rate * *d->number / d->strain;
            nsPerStep = d->nsPerParticleStep;
        }
    std::vector<double> rates;
    for (const auto& p : scene.protocols) {
        if (p.kind != "biaxial_strain") {
            out << "  protocol " << p.kind << ": runs until its own criterion (not estimated)\n";
            continue;
        }
        const double rate = p.number("rate"), strain = p.number("strain");
        rates.push_back(rate);
        out << "  protocol biaxial_strain: rate " << fmt("%g", rate) << " to strain "
            << fmt("%g", strain);
        if (stepFactor > 0) {
            const double steps = stepFactor * strain / (rate * scene.run.dt);
            out << ": about " << fmt("%.3g", steps) << " steps, "
                << fmt("%.3g", steps * n * nsPerStep * 1e-9) << " s per sample on one core at "
                << fmt("%.0f", nsPerStep) << " ns/particle-step (the study's measurement)";
        }
        out << "\n";
    }

    if (!table) {
        out << "\nNo accuracy table found; looked at:\n";
        for (const auto& c : tableCandidates) out << "  " << c << "\n";
        out << "Run bench/accuracy_study to make one (results/accuracy/study.toml), or point "
               "GRAINS_ACCURACY_TABLE at it.\n";
        return;
    }
    const StudyTable& t = *table;
    out << "\nWhat the accuracy study found (" << t.path << ", " << t.date
        << "; N = " << fmt("%.0f", t.n) << ", " << fmt("%.0f", t.samples)
        << " paired samples per setting, biaxial_strain at rate " << fmt("%g", t.rate)
        << " to strain " << fmt("%g", t.strain) << ", p0 " << fmt("%g", t.p0)
        << "; errors are paired biases against each sweep's reference, +- one standard "
           "error; results/accuracy/REPORT.md explains them):\n";
    auto numeric = [&](const std::string& sweep, const std::string& what, double v) {
        std::string note;
        const StudyRow* row = rowFor(t, sweep, v, note);
        printRow(out, what, fmt("%g", v), row, defaultRow(t, sweep), note);
    };
    numeric("dt", "dt", scene.run.dt);
    numeric("skin", "skin", scene.run.skin);
    numeric("sort", "sort_every", static_cast<double>(scene.run.sortEvery));
    printRow(out, "precision", scene.run.precision, rowForText(t, "precision", scene.run.precision),
             defaultRow(t, "precision"), "");
    for (double r : rates) numeric("rate", "loading rate", r);
    numeric("drag", "global drag rate", effects.has(kGlobalDrag) ? scene.drag.rate : 0.0);
    if (scene.contact.gammaN == scene.contact.gammaT)
        numeric("gamma", "pair drag gamma_n=t", scene.contact.gammaN);
    else
        printRow(out, "pair drag", "gamma_n!=t", nullptr, nullptr,
                 "the study varies gamma_n = gamma_t together");
    // Rotation: the study row at the nearest studied mu.
    double nearestMu = -1, dist = INFINITY;
    for (const auto& r : t.rows)
        if (r.sweep == "rotation" && std::fabs(r.mu - scene.contact.mu) < dist)
            dist = std::fabs(r.mu - scene.contact.mu), nearestMu = r.mu;
    const std::string rot = effects.has(kRotation) ? "true" : "false";
    printRow(
        out, "rotation", rot == "true" ? "on" : "off", rowForText(t, "rotation", rot, nearestMu),
        rowForText(t, "rotation", "true", nearestMu),
        nearestMu == scene.contact.mu ? std::string() : "study row at mu " + fmt("%g", nearestMu));
    if (scene.run.kernel == "scalar")
        out << "  note: kernel = \"scalar\" is the reference kernel, several times slower than "
               "the SIMD one the study timed\n";
}

}  // namespace grains
