#include "dyad/assur/data.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "dyad/assur/equations.hpp"
#include "dyad/assur/sweep.hpp"

namespace dyad {

void BodyState::setAngle(double angle)
{
    phi = angle;
    c = std::cos(angle);
    s = std::sin(angle);
}

Data::Data(const Mechanism& mechanism, const Plan& plan)
{
    bodies.resize(mechanism.links().size());
    for (std::size_t l = 0; l < bodies.size(); ++l) bodies[l].r = mechanism.links()[l].origin;

    x.resize(plan.actuators.size());
    xd.assign(plan.actuators.size(), 0.0);
    xdd.assign(plan.actuators.size(), 0.0);
    for (std::size_t k = 0; k < plan.actuators.size(); ++k) x[k] = drawnCoordinate(mechanism, plan.actuators[k]);

    groups.resize(plan.groups.size());
    for (std::size_t g = 0; g < plan.groups.size(); ++g) {
        const auto rows = static_cast<Eigen::Index>(plan.groups[g].rows.size());
        const auto columns = static_cast<Eigen::Index>(3 * plan.groups[g].links.size());
        GroupWorkspace& w = groups[g];
        w.jacobian.setZero(rows, columns);
        w.residual.setZero(rows);
        w.step.setZero(columns);
        w.rhs.setZero(rows);
        if (rows != columns) continue;
        // Factor J_kk at the drawn configuration, so that the LU is never uninitialised.
        w.lu = Eigen::PartialPivLU<Eigen::MatrixXd>(rows);
        assembleGroup(mechanism, plan, plan.groups[g], bodies, x, w, true);
        w.lu.compute(w.jacobian);
    }
}

void checkData(const Mechanism& mechanism, const Plan& plan, const Data& data, std::string_view function)
{
    const auto refuse = [&](const std::string& why) {
        return std::invalid_argument(fmt::format("{}: the Data was not built for this plan: {}", function, why));
    };
    if (data.bodies.size() != mechanism.links().size())
        throw refuse(fmt::format("it holds {} body states for {} links", data.bodies.size(), mechanism.links().size()));
    if (data.x.size() != plan.actuators.size() || data.xd.size() != plan.actuators.size() ||
        data.xdd.size() != plan.actuators.size())
        throw refuse(fmt::format("it holds {} driver coordinates, the plan has {} actuators", data.x.size(),
                                 plan.actuators.size()));
    if (data.groups.size() != plan.groups.size())
        throw refuse(
            fmt::format("it has {} group workspaces, the plan {} groups", data.groups.size(), plan.groups.size()));
    for (std::size_t g = 0; g < plan.groups.size(); ++g) {
        const Group& group = plan.groups[g];
        const Eigen::MatrixXd& jacobian = data.groups[g].jacobian;
        const auto rows = static_cast<Eigen::Index>(group.rows.size());
        const auto columns = static_cast<Eigen::Index>(3 * group.links.size());
        if (jacobian.rows() != rows || jacobian.cols() != columns)
            throw refuse(fmt::format("group {} ({}) has {} rows and {} unknowns, its workspace is {}×{}", g,
                                     group.label(mechanism), rows, columns, jacobian.rows(), jacobian.cols()));
    }
}

}  // namespace dyad
