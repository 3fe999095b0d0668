// The theory command front: key=value settings, error codes and suggestions, CSV output.
#include "screwdem/theory/theory_cli.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

namespace screwdem::theory {
namespace {

TEST(TheoryCli, UnknownKeySuggestsClosestAndListsKeys) {
    std::ostringstream out, err;
    const int rc = run_theory_command("couette", {{"phi_maen", "0.75"}}, "", out, err);
    EXPECT_EQ(rc, 2);
    EXPECT_NE(err.str().find("did you mean 'phi_mean'"), std::string::npos) << err.str();
    EXPECT_NE(err.str().find("mu_base_over_mu"), std::string::npos);
}

TEST(TheoryCli, BadValueAndUnknownCommand) {
    std::ostringstream out, err;
    EXPECT_EQ(run_theory_command("couette", {{"r_i", "abc"}}, "", out, err), 2);
    EXPECT_EQ(run_theory_command("couette", {{"shear_operator", "cartesian"}}, "", out, err), 2);
    EXPECT_NE(err.str().find("printed|tensor_laplacian"), std::string::npos) << err.str();
    EXPECT_EQ(run_theory_command("couete", {}, "", out, err), 2);
    EXPECT_NE(err.str().find("did you mean 'couette'"), std::string::npos) << err.str();
    EXPECT_EQ(run_theory_command("couette", {{"r_o", "0.1"}}, "", out, err), 2);  // r_o < r_i
}

TEST(TheoryCli, PlugFlowPrintsScalarsAndWritesCsv) {
    const std::string path = std::string(SCREWDEM_BINARY_DIR) + "/theory_cli_plug.csv";
    std::ostringstream out, err;
    // x = p/(2 R_b) = 0.04/0.04 = 1: v_z/(omega R_b) = pi/(pi^2 + 1).
    const int rc = run_theory_command("plug-flow", {{"pitch", "0.04"}, {"barrel_radius", "0.02"}}, path, out, err);
    ASSERT_EQ(rc, 0) << err.str();
    EXPECT_NE(out.str().find("x=1\n"), std::string::npos) << out.str();
    EXPECT_NE(out.str().find("optimum_x_axial_velocity=3.14159265"), std::string::npos);
    std::istringstream lines(out.str());
    std::string line;
    double ratio = -1.0;
    while (std::getline(lines, line))
        if (line.rfind("axial_velocity_over_omega_Rb=", 0) == 0) ratio = std::stod(line.substr(29));
    EXPECT_NEAR(ratio, 3.141592653589793 / (9.869604401089358 + 1.0), 1e-9);
    std::ifstream f(path);
    std::getline(f, line);
    EXPECT_EQ(line.rfind("x[-],pitch[m],v_z[m/s]", 0), 0u) << line;
    int rows = 0;
    while (std::getline(f, line)) ++rows;
    EXPECT_EQ(rows, 100);
}

TEST(TheoryCli, CouetteAndPlaneShearRun) {
    std::ostringstream out, err;
    ASSERT_EQ(run_theory_command("couette", {{"intervals", "50"}, {"shear_operator", "tensor_laplacian"}}, "", out, err), 0)
        << err.str();
    EXPECT_NE(out.str().find("p_c="), std::string::npos);
    EXPECT_NE(out.str().find("slip_velocity="), std::string::npos);
    ASSERT_EQ(run_theory_command("plane-shear", {{"closure", "pressure"}, {"p_c", "12"}}, "", out, err), 0) << err.str();
    EXPECT_NE(out.str().find("p_c=12\n"), std::string::npos) << out.str();
}

TEST(TheoryCli, JanssenFitFromCsv) {
    const std::string in = std::string(SCREWDEM_BINARY_DIR) + "/theory_cli_janssen_in.csv";
    {
        std::ofstream f(in);
        f.precision(17);
        f << "zeta[m],sigma[Pa]\n";
        for (int i = 0; i < 6; ++i) f << 0.1 * i << ',' << 500.0 * std::exp(-4.0 * 0.1 * i) << '\n';
    }
    std::ostringstream out, err;
    ASSERT_EQ(run_theory_command("janssen-fit", {{"input", in}}, "", out, err), 0) << err.str();
    EXPECT_NE(out.str().find("decay_rate=4\n"), std::string::npos) << out.str();
    EXPECT_NE(out.str().find("decay_length=0.25\n"), std::string::npos) << out.str();
}

TEST(TheoryCli, ParameterListing) {
    EXPECT_EQ(theory_command_names().size(), 6u);
    bool found = false;
    for (const auto& i : theory_parameters("couette"))
        if (i.key == "ell_over_dp") {
            found = true;
            EXPECT_EQ(i.default_value, "10");
        }
    EXPECT_TRUE(found);
    EXPECT_TRUE(theory_parameters("nope").empty());
}

}  // namespace
}  // namespace screwdem::theory
