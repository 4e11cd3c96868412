// Embeds grains through its public API (docs/library.md): a scene from TOML text, one
// sample run through every protocol, then the engine driven step by step.
//   grains_consumer        prints the version, the sample's peak and the engine's state
// Includes every public header, so building this checks that each is installed and
// self-contained.
#include <cstdio>
#include <exception>

#include "core/Box.hpp"
#include "core/BoxControl.hpp"
#include "core/Engine.hpp"
#include "core/Error.hpp"
#include "core/Observables.hpp"
#include "core/ParticleStore.hpp"
#include "core/SceneSetup.hpp"
#include "core/config/SceneConfig.hpp"
#include "core/config/SceneDoc.hpp"
#include "core/config/SceneParser.hpp"
#include "core/io/Hdf5File.hpp"
#include "core/io/LammpsData.hpp"
#include "core/io/LammpsDump.hpp"
#include "core/io/XdmfParticles.hpp"
#include "protocols/EnsembleRunner.hpp"
#include "protocols/ResultFile.hpp"
#include "protocols/SampleRecord.hpp"
#include "protocols/SampleRunner.hpp"
#include "protocols/analysis/AvalancheCatalogue.hpp"
#include "protocols/analysis/DamageModulus.hpp"
#include "protocols/analysis/LinearFit.hpp"
#include "protocols/analysis/LoadCurveStatistics.hpp"
#include "protocols/analysis/MohrCoulomb.hpp"
#include "protocols/analysis/PowerLawFit.hpp"
#include "protocols/analysis/StrainCorrelation.hpp"
#include "protocols/analysis/StrainField.hpp"

// The same scene as tests/PackageInstallTest.cpp computes in-process.
const char* kScene = R"([system]
n = 100
seed = 3
[contact]
mu = 0.5
[[protocol]]
kind = "compress"
p0 = 0.01
record_every = 500
[[protocol]]
kind = "biaxial_strain"
p0 = 0.01
rate = 1e-3
strain = 0.03
record_every = 50
)";

int main() {
    try {
        const grains::SceneConfig scene = grains::parseSceneText(kScene, "consumer");
        std::printf("grains %s\n", grains::grainsVersion().c_str());

        const grains::SampleRecord r = grains::runSample(scene, 0, 11, 1, nullptr);
        const auto& strain = r.protocols.at(1).values;
        std::printf("sample: %zu particles, %lld steps, sigma_f %.17g, eps_f %.17g\n",
                    r.final.x.size(), static_cast<long long>(r.steps), strain.at("sigma_f"),
                    strain.at("eps_f"));

        grains::InitialState init = grains::makeInitialState(scene, 11);
        grains::Engine engine(std::move(init.particles), init.box,
                              grains::engineSettingsFor(scene));
        engine.step(500);
        const grains::Observables o = engine.observe();
        std::printf("engine: step %lld, sxx %.17g, syy %.17g, contacts %.17g\n",
                    static_cast<long long>(o.step), o.sxx, o.syy, o.contacts);
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "grains_consumer: %s\n", e.what());
        return 1;
    }
}
