// The four-bar in Simbody (simbody_fourbar.hpp): crank and rocker on Pin mobilizers to
// ground, the coupler on a Pin on the crank, the loop closed at Q by two PointInPlane
// constraints (x and y of the coupler's frame; a Ball would add a redundant z row). Body
// frames sit at each link's first point, aligned with ground as drawn. The crank follows a
// Motion::Custom reading the configuration's angle, rate and acceleration.
#include "simbody_fourbar.hpp"

#include <Simbody.h>

namespace dyad::bench {

namespace {

/// The crank's prescribed rotation from its drawn angle, its rate and acceleration.
struct CrankDrive {
    double q = 0.0, u = 0.0, udot = 0.0;
};

class CrankMotion : public SimTK::Motion::Custom::Implementation {
public:
    explicit CrankMotion(const CrankDrive* drive) : drive_(drive) {}
    Implementation* clone() const override { return new CrankMotion(*this); }
    SimTK::Motion::Level getLevel(const SimTK::State&) const override { return SimTK::Motion::Position; }
    void calcPrescribedPosition(const SimTK::State&, int, SimTK::Real* q) const override { q[0] = drive_->q; }
    void calcPrescribedPositionDot(const SimTK::State&, int, SimTK::Real* qdot) const override { qdot[0] = drive_->u; }
    void calcPrescribedPositionDotDot(const SimTK::State&, int, SimTK::Real* qdotdot) const override
    {
        qdotdot[0] = drive_->udot;
    }

private:
    const CrankDrive* drive_;
};

SimTK::Vec3 in3d(const FourBarModel::Point& p) { return {p[0], p[1], 0.0}; }
std::array<double, 2> in2d(const SimTK::Vec3& v) { return {v[0], v[1]}; }
FourBarModel::Point minus(const FourBarModel::Point& a, const FourBarModel::Point& b)
{
    return {a[0] - b[0], a[1] - b[1]};
}

}  // namespace

struct SimbodyFourBar::Model {
    static constexpr double kAccuracy = 1e-14;
    SimTK::MultibodySystem system;
    SimTK::SimbodyMatterSubsystem matter{system};
    SimTK::GeneralForceSubsystem forces{system};
    SimTK::MobilizedBody::Pin crank, coupler, rocker;
    SimTK::Constraint::PointInPlane closeX, closeY;
    CrankDrive drive;
    SimTK::State state;
    SimTK::Vector_<SimTK::SpatialVec> reactions;
    double crankAngle = 0.0;

    explicit Model(const FourBarModel& m) : crankAngle(m.crankAngle)
    {
        const std::array<FourBarModel::Point, 3> origin{m.O, m.P, m.R};
        const auto body = [&](int k) {
            const SimTK::Vec3 com = in3d(minus(m.com[k], origin[k]));
            const SimTK::Inertia aboutCom(m.inertia[k]);  // Simbody's inertia is about the body origin
            return SimTK::Body::Rigid(
                SimTK::MassProperties(m.mass[k], com, aboutCom.shiftFromMassCenter(com, m.mass[k])));
        };
        const SimTK::Transform atOrigin;
        crank = SimTK::MobilizedBody::Pin(matter.Ground(), SimTK::Transform(in3d(m.O)), body(0), atOrigin);
        coupler = SimTK::MobilizedBody::Pin(crank, SimTK::Transform(in3d(minus(m.P, m.O))), body(1), atOrigin);
        rocker = SimTK::MobilizedBody::Pin(matter.Ground(), SimTK::Transform(in3d(m.R)), body(2), atOrigin);
        const FourBarModel::Point onCoupler = minus(m.Q, m.P), onRocker = minus(m.Q, m.R);
        closeX =
            SimTK::Constraint::PointInPlane(coupler, SimTK::UnitVec3(1, 0, 0), onCoupler[0], rocker, in3d(onRocker));
        closeY =
            SimTK::Constraint::PointInPlane(coupler, SimTK::UnitVec3(0, 1, 0), onCoupler[1], rocker, in3d(onRocker));
        SimTK::Force::UniformGravity(forces, matter, in3d(m.gravity));
        SimTK::Motion::Custom(crank, new CrankMotion(&drive));
        system.realizeTopology();
        state = system.getDefaultState();
    }
};

SimbodyFourBar::SimbodyFourBar(const FourBarModel& model) : model_(std::make_unique<Model>(model)) {}
SimbodyFourBar::~SimbodyFourBar() = default;

void SimbodyFourBar::solve(double x, double xd, double xdd, FourBarResult& out)
{
    Model& m = *model_;
    m.drive = {x - m.crankAngle, xd, xdd};
    m.state.setTime(m.state.getTime() + 1.0);     // a new time: the Motion is evaluated again
    m.system.project(m.state, Model::kAccuracy);  // prescribe and project q, then u
    m.system.realize(m.state, SimTK::Stage::Acceleration);
    m.matter.calcMobilizerReactionForces(m.state, m.reactions);  // on the child body, at its frame M
    out.torque = -m.matter.getMotionMultipliers(m.state)[0];
    out.FO = in2d(m.reactions[m.crank.getMobilizedBodyIndex()][1]);
    out.FP = in2d(m.reactions[m.coupler.getMobilizedBodyIndex()][1]);
    out.FR = in2d(m.reactions[m.rocker.getMobilizedBodyIndex()][1]);
    // Constraint forces carry the opposite sign of applied ones; body [1] is the follower (rocker).
    const SimTK::Vec3 onRocker = m.closeX.getConstrainedBodyForcesAsVector(m.state)[1][1] +
                                 m.closeY.getConstrainedBodyForcesAsVector(m.state)[1][1];
    out.FQ = in2d(-onRocker);
    out.omega2 = m.coupler.getBodyAngularVelocity(m.state)[2];
    out.omega3 = m.rocker.getBodyAngularVelocity(m.state)[2];
    out.alpha2 = m.coupler.getBodyAngularAcceleration(m.state)[2];
    out.alpha3 = m.rocker.getBodyAngularAcceleration(m.state)[2];
}

}  // namespace dyad::bench
