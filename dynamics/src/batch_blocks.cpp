// The group-major passes of a batch (batch_blocks.hpp). Every expression is the scalar
// kernel's (patterns/crank.cpp, patterns/rrr.cpp, addMassWrench), component by component in
// the order Eigen evaluates it, so that each value has the bits evaluate() gives; the
// build compiles this unit without floating-point contraction and without errno from sqrt
// (so that the square root vectorises), like the kernels' units.
#include "batch_blocks.hpp"

#include <cmath>
#include <type_traits>

// The arrays of a loop are distinct, or one array at the same step (never overlapping at an
// offset): no step depends on another, which the compiler cannot prove for so many arrays.
// (WebAssembly without its SIMD extension has no vectors: no pragma there.)
#if defined(__clang__) && defined(__wasm__) && !defined(__wasm_simd128__)
#define DYAD_INDEPENDENT_STEPS
#elif defined(__clang__)
#define DYAD_INDEPENDENT_STEPS _Pragma("clang loop vectorize(assume_safety)")
#elif defined(__GNUC__)
#define DYAD_INDEPENDENT_STEPS _Pragma("GCC ivdep")
#else
#define DYAD_INDEPENDENT_STEPS
#endif

namespace dyad::detail {

namespace {

/// f(std::bool_constant<b>...) for the run-time flags b: one loop per combination, each
/// without the branches of the flags.
template <class F>
void withFlags(F&& f)
{
    f();
}
template <class F, class... Flags>
void withFlags(F&& f, bool first, Flags... rest)
{
    if (first)
        withFlags([&](auto... tail) { f(std::true_type{}, tail...); }, rest...);
    else
        withFlags([&](auto... tail) { f(std::false_type{}, tail...); }, rest...);
}

/// patterns::weighed on the components, the same expressions in the same order: the body's
/// gravity and inertia added to (fx, fy, moment).
inline void addMass(const patterns::BodyWeight& w, double c, double s, double ax, double ay, double omega, double alpha,
                    double& fx, double& fy, double& moment)
{
    const double armX = c * w.com.x() - s * w.com.y();  // G − r
    const double armY = s * w.com.x() + c * w.com.y();
    const double omegaSq = omega * omega;
    const double forceX = w.weight.x() - w.inertialMass * ((ax + alpha * -armY) - omegaSq * armX);
    const double forceY = w.weight.y() - w.inertialMass * ((ay + alpha * armX) - omegaSq * armY);
    fx += forceX;
    fy += forceY;
    moment += -w.inertia * alpha + (armX * forceY - armY * forceX);
}

template <bool OnGround, bool OriginAtPin>
void crankForward(const patterns::CrankTerms& t, const BlockArrays& io, std::size_t n)
{
    const MotionArrays& b = io.bodies[t.body];
    const MotionArrays& k = io.bodies[t.known];
    const BodyState& ref = io.ground;
    {
        double* phi = b.phi;
        double* c = b.c;
        double* s = b.s;
        double* omega = b.omega;
        double* alpha = b.alpha;
        const double* x = io.x + t.driver;
        const double* xd = io.xd + t.driver;
        const double* xdd = io.xdd + t.driver;
        const std::size_t stride = io.actuators;
        const double sign = t.sign, offset = t.offset, refPhi = ref.phi, refOmega = ref.omega, refAlpha = ref.alpha;
        for (std::size_t q = 0; q < n; ++q) {  // the sines and cosines: libm, step by step
            const double angle = refPhi + sign * (x[q * stride] - offset);
            phi[q] = angle;
            c[q] = std::cos(angle);
            s[q] = std::sin(angle);
            omega[q] = refOmega + sign * xd[q * stride];
            alpha[q] = refAlpha + sign * xdd[q * stride];
        }
    }
    const double* c = b.c;
    const double* s = b.s;
    const double* omega = b.omega;
    const double* alpha = b.alpha;
    double* rx = b.x;
    double* ry = b.y;
    double* vx = b.vx;
    double* vy = b.vy;
    double* ax = b.ax;
    double* ay = b.ay;
    const double* kc = k.c;
    const double* ks = k.s;
    const double* krx = k.x;
    const double* kry = k.y;
    const double* kvx = k.vx;
    const double* kvy = k.vy;
    const double* kax = k.ax;
    const double* kay = k.ay;
    const double* kw = k.omega;
    const double* kal = k.alpha;
    const double pkx = t.pinOnKnown.x(), pky = t.pinOnKnown.y();
    const double pbx = t.pinOnBody.x(), pby = t.pinOnBody.y();
    DYAD_INDEPENDENT_STEPS
    for (std::size_t q = 0; q < n; ++q) {
        double onKnownX = pkx, onKnownY = pky;  // O − r_k
        if constexpr (!OnGround) {
            onKnownX = kc[q] * pkx - ks[q] * pky;
            onKnownY = ks[q] * pkx + kc[q] * pky;
        }
        double onBodyX = 0.0, onBodyY = 0.0;  // O − r_b
        if constexpr (!OriginAtPin) {
            onBodyX = c[q] * pbx - s[q] * pby;
            onBodyY = s[q] * pbx + c[q] * pby;
        }
        const double Ox = OnGround ? onKnownX : krx[q] + onKnownX;
        const double Oy = OnGround ? onKnownY : kry[q] + onKnownY;
        rx[q] = OriginAtPin ? Ox : Ox - onBodyX;
        ry[q] = OriginAtPin ? Oy : Oy - onBodyY;
        const double w = omega[q], al = alpha[q];
        double vOx = 0.0, vOy = 0.0, aOx = 0.0, aOy = 0.0;
        if constexpr (!OnGround) {
            vOx = kvx[q] + kw[q] * -onKnownY;
            vOy = kvy[q] + kw[q] * onKnownX;
            const double kwSq = kw[q] * kw[q];
            aOx = (kax[q] + kal[q] * -onKnownY) - kwSq * onKnownX;
            aOy = (kay[q] + kal[q] * onKnownX) - kwSq * onKnownY;
        }
        vx[q] = OriginAtPin ? vOx : vOx - w * -onBodyY;
        vy[q] = OriginAtPin ? vOy : vOy - w * onBodyX;
        ax[q] = OriginAtPin ? aOx : (aOx - al * -onBodyY) + (w * w) * onBodyX;
        ay[q] = OriginAtPin ? aOy : (aOy - al * onBodyX) + (w * w) * onBodyY;
    }
}

template <bool AGround, bool CGround, bool IAtA, bool JAtC>
void rrrForward(const patterns::RRRTerms& t, const BlockArrays& io, std::size_t n)
{
    const MotionArrays& ka = io.bodies[t.a];
    const MotionArrays& kc = io.bodies[t.c];
    const MotionArrays& bi = io.bodies[t.i];
    const MotionArrays& bj = io.bodies[t.j];
    const double* kaC = ka.c;
    const double* kaS = ka.s;
    const double* kaX = ka.x;
    const double* kaY = ka.y;
    const double* kaVx = ka.vx;
    const double* kaVy = ka.vy;
    const double* kaAx = ka.ax;
    const double* kaAy = ka.ay;
    const double* kaW = ka.omega;
    const double* kaAl = ka.alpha;
    const double* kcC = kc.c;
    const double* kcS = kc.s;
    const double* kcX = kc.x;
    const double* kcY = kc.y;
    const double* kcVx = kc.vx;
    const double* kcVy = kc.vy;
    const double* kcAx = kc.ax;
    const double* kcAy = kc.ay;
    const double* kcW = kc.omega;
    const double* kcAl = kc.alpha;
    double* iC = bi.c;
    double* iS = bi.s;
    double* iX = bi.x;
    double* iY = bi.y;
    double* iVx = bi.vx;
    double* iVy = bi.vy;
    double* iAx = bi.ax;
    double* iAy = bi.ay;
    double* iW = bi.omega;
    double* iAl = bi.alpha;
    double* jC = bj.c;
    double* jS = bj.s;
    double* jX = bj.x;
    double* jY = bj.y;
    double* jVx = bj.vx;
    double* jVy = bj.vy;
    double* jAx = bj.ax;
    double* jAy = bj.ay;
    double* jW = bj.omega;
    double* jAl = bj.alpha;
    double* failed = io.failed;
    const double pax = t.pinAOnKnown.x(), pay = t.pinAOnKnown.y();
    const double pcx = t.pinCOnKnown.x(), pcy = t.pinCOnKnown.y();
    const double pix = t.pinAOnI.x(), piy = t.pinAOnI.y();
    const double pjx = t.pinCOnJ.x(), pjy = t.pinCOnJ.y();
    const double uABx = t.unitAB.x(), uABy = t.unitAB.y();
    const double uCBx = t.unitCB.x(), uCBy = t.unitCB.y();
    const double lengths = t.L1sq - t.L2sq;
    const double L1sq = t.L1sq, invL1sq = t.invL1sq, invL1 = t.invL1, invL2 = t.invL2, invL1L2 = t.invL1L2;
    const double degenerateSq = t.degenerateSq, sigma = t.sigma;
    DYAD_INDEPENDENT_STEPS
    for (std::size_t q = 0; q < n; ++q) {
        double armAx = pax, armAy = pay, armCx = pcx, armCy = pcy;  // A − r_a, C − r_c
        if constexpr (!AGround) {
            armAx = kaC[q] * pax - kaS[q] * pay;
            armAy = kaS[q] * pax + kaC[q] * pay;
        }
        if constexpr (!CGround) {
            armCx = kcC[q] * pcx - kcS[q] * pcy;
            armCy = kcS[q] * pcx + kcC[q] * pcy;
        }
        const double Ax = AGround ? armAx : kaX[q] + armAx, Ay = AGround ? armAy : kaY[q] + armAy;
        const double Cx = CGround ? armCx : kcX[q] + armCx, Cy = CGround ? armCy : kcY[q] + armCy;
        const double dx = Cx - Ax, dy = Cy - Ay;
        const double distanceSq = dx * dx + dy * dy;
        const double inverseSq = 1.0 / distanceSq;
        const double along = 0.5 * (lengths + distanceSq) * inverseSq;
        const double heightSq = L1sq * inverseSq - along * along;
        const double relative = heightSq * distanceSq * invL1sq;
        const double height = std::sqrt(heightSq > 0.0 ? heightSq : 0.0);
        const double h = sigma * height;
        const double Bx = (Ax + along * dx) + h * -dy, By = (Ay + along * dy) + h * dx;
        const double r1x = Bx - Ax, r1y = By - Ay, r2x = Bx - Cx, r2y = By - Cy;
        const double e1x = r1x * invL1, e1y = r1y * invL1, e2x = r2x * invL2, e2y = r2y * invL2;
        const double ci = uABx * e1x + uABy * e1y, si = uABx * e1y - uABy * e1x;
        const double cj = uCBx * e2x + uCBy * e2y, sj = uCBx * e2y - uCBy * e2x;
        iC[q] = ci;
        iS[q] = si;
        jC[q] = cj;
        jS[q] = sj;
        double armIx = 0.0, armIy = 0.0, armJx = 0.0, armJy = 0.0;  // A − r_i, C − r_j
        if constexpr (!IAtA) {
            armIx = ci * pix - si * piy;
            armIy = si * pix + ci * piy;
        }
        if constexpr (!JAtC) {
            armJx = cj * pjx - sj * pjy;
            armJy = sj * pjx + cj * pjy;
        }
        iX[q] = IAtA ? Ax : Ax - armIx;
        iY[q] = IAtA ? Ay : Ay - armIy;
        jX[q] = JAtC ? Cx : Cx - armJx;
        jY[q] = JAtC ? Cy : Cy - armJy;
        const double det = r1x * r2y - r1y * r2x;
        const double sine = det * invL1L2;
        // rrrForward's checks: concentric circles, no assembly or a toggle, a singular velocity.
        failed[q] += (distanceSq > degenerateSq ? 0.0 : 1.0) + (relative > kClosedFormEpsilon ? 0.0 : 1.0) +
                     (std::abs(sine) > kClosedFormSingularSine ? 0.0 : 1.0);
        const double inverseDet = 1.0 / det;
        double vAx = 0.0, vAy = 0.0, vCx = 0.0, vCy = 0.0, aAx = 0.0, aAy = 0.0, aCx = 0.0, aCy = 0.0;
        if constexpr (!AGround) {
            vAx = kaVx[q] + kaW[q] * -armAy;
            vAy = kaVy[q] + kaW[q] * armAx;
            const double wSq = kaW[q] * kaW[q];
            aAx = (kaAx[q] + kaAl[q] * -armAy) - wSq * armAx;
            aAy = (kaAy[q] + kaAl[q] * armAx) - wSq * armAy;
        }
        if constexpr (!CGround) {
            vCx = kcVx[q] + kcW[q] * -armCy;
            vCy = kcVy[q] + kcW[q] * armCx;
            const double wSq = kcW[q] * kcW[q];
            aCx = (kcAx[q] + kcAl[q] * -armCy) - wSq * armCx;
            aCy = (kcAy[q] + kcAl[q] * armCx) - wSq * armCy;
        }
        const double bx = vCx - vAx, by = vCy - vAy;
        const double wi = (bx * r2x + by * r2y) * inverseDet;
        const double wj = (bx * r1x + by * r1y) * inverseDet;
        iW[q] = wi;
        jW[q] = wj;
        iVx[q] = IAtA ? vAx : vAx - wi * -armIy;
        iVy[q] = IAtA ? vAy : vAy - wi * armIx;
        jVx[q] = JAtC ? vCx : vCx - wj * -armJy;
        jVy[q] = JAtC ? vCy : vCy - wj * armJx;
        const double wiSq = wi * wi, wjSq = wj * wj;
        const double ex = (aCx - wjSq * r2x) - (aAx - wiSq * r1x);
        const double ey = (aCy - wjSq * r2y) - (aAy - wiSq * r1y);
        const double ai = (ex * r2x + ey * r2y) * inverseDet;
        const double aj = (ex * r1x + ey * r1y) * inverseDet;
        iAl[q] = ai;
        jAl[q] = aj;
        iAx[q] = IAtA ? aAx : (aAx - ai * -armIy) + wiSq * armIx;
        iAy[q] = IAtA ? aAy : (aAy - ai * armIx) + wiSq * armIy;
        jAx[q] = JAtC ? aCx : (aCx - aj * -armJy) + wjSq * armJx;
        jAy[q] = JAtC ? aCy : (aCy - aj * armJx) + wjSq * armJy;
    }
}

template <bool OriginAtPin>
void crankBackward(const patterns::CrankTerms& t, const BlockArrays& io, std::size_t n)
{
    const MotionArrays& b = io.bodies[t.body];
    const WrenchArrays& e = io.effective[t.body];
    const WrenchArrays& ek = io.effective[t.known];
    const MotionArrays& k = io.bodies[t.known];
    const double* c = b.c;
    const double* s = b.s;
    const double* rx = b.x;
    const double* ry = b.y;
    const double* ax = b.ax;
    const double* ay = b.ay;
    const double* omega = b.omega;
    const double* alpha = b.alpha;
    const double* efx = e.fx;
    const double* efy = e.fy;
    const double* em = e.moment;
    const double* krx = k.x;
    const double* kry = k.y;
    double* kfx = ek.fx;
    double* kfy = ek.fy;
    double* km = ek.moment;
    double* reactionX = io.reactions[t.joint].fx;
    double* reactionY = io.reactions[t.joint].fy;
    double* effort = io.efforts[t.driver];
    const double pbx = t.pinOnBody.x(), pby = t.pinOnBody.y();
    const double reactionSign = -t.reactionSign, effortSign = t.effortSign;
    const patterns::BodyWeight weight = t.weight;
    DYAD_INDEPENDENT_STEPS
    for (std::size_t q = 0; q < n; ++q) {
        double fx = efx[q], fy = efy[q], moment = em[q];
        addMass(weight, c[q], s[q], ax[q], ay[q], omega[q], alpha[q], fx, fy, moment);
        double onBodyX = 0.0, onBodyY = 0.0;  // O − r_b
        if constexpr (!OriginAtPin) {
            onBodyX = c[q] * pbx - s[q] * pby;
            onBodyY = s[q] * pbx + c[q] * pby;
        }
        const double torque = OriginAtPin ? -moment : (onBodyX * fy - onBodyY * fx) - moment;
        reactionX[q] = reactionSign * fx;
        reactionY[q] = reactionSign * fy;
        effort[q] = effortSign * torque;
        // b pushes on k at O with W.f (on ground: into the ground's arrays, which no step reads)
        kfx[q] += fx;
        kfy[q] += fy;
        const double dx = (rx[q] + onBodyX) - krx[q], dy = (ry[q] + onBodyY) - kry[q];
        km[q] += dx * fy - dy * fx;
    }
}

template <bool IAtA, bool JAtC>
void rrrBackward(const patterns::RRRTerms& t, const BlockArrays& io, std::size_t n)
{
    const MotionArrays& bi = io.bodies[t.i];
    const MotionArrays& bj = io.bodies[t.j];
    const WrenchArrays& ei = io.effective[t.i];
    const WrenchArrays& ej = io.effective[t.j];
    const double* iC = bi.c;
    const double* iS = bi.s;
    const double* iX = bi.x;
    const double* iY = bi.y;
    const double* iAx = bi.ax;
    const double* iAy = bi.ay;
    const double* iW = bi.omega;
    const double* iAl = bi.alpha;
    const double* jC = bj.c;
    const double* jS = bj.s;
    const double* jX = bj.x;
    const double* jY = bj.y;
    const double* jAx = bj.ax;
    const double* jAy = bj.ay;
    const double* jW = bj.omega;
    const double* jAl = bj.alpha;
    const double* eiX = ei.fx;
    const double* eiY = ei.fy;
    const double* eiM = ei.moment;
    const double* ejX = ej.fx;
    const double* ejY = ej.fy;
    const double* ejM = ej.moment;
    const double* aX = io.bodies[t.a].x;
    const double* aY = io.bodies[t.a].y;
    const double* cX = io.bodies[t.c].x;
    const double* cY = io.bodies[t.c].y;
    double* eaX = io.effective[t.a].fx;
    double* eaY = io.effective[t.a].fy;
    double* eaM = io.effective[t.a].moment;
    double* ecX = io.effective[t.c].fx;
    double* ecY = io.effective[t.c].fy;
    double* ecM = io.effective[t.c].moment;
    double* fAx = io.reactions[t.joints[0]].fx;
    double* fAy = io.reactions[t.joints[0]].fy;
    double* fBx = io.reactions[t.joints[1]].fx;
    double* fBy = io.reactions[t.joints[1]].fy;
    double* fCx = io.reactions[t.joints[2]].fx;
    double* fCy = io.reactions[t.joints[2]].fy;
    double* failed = io.failed;
    const double pBx = t.pinBOnI.x(), pBy = t.pinBOnI.y();
    const double toAx = t.BtoA.x(), toAy = t.BtoA.y(), toCx = t.BtoC.x(), toCy = t.BtoC.y();
    const double invL1L2 = t.invL1L2;
    const double signA = t.reactionSign[0], signB = t.reactionSign[1], signC = t.reactionSign[2];
    const patterns::BodyWeight weightI = t.weightI, weightJ = t.weightJ;
    DYAD_INDEPENDENT_STEPS
    for (std::size_t q = 0; q < n; ++q) {
        const double ci = iC[q], si = iS[q], cj = jC[q], sj = jS[q];
        const double Bx = iX[q] + (ci * pBx - si * pBy), By = iY[q] + (si * pBx + ci * pBy);
        // A − B and C − B: from the frame origins where they are the pins, else turned.
        const double rax = IAtA ? iX[q] - Bx : ci * toAx - si * toAy;
        const double ray = IAtA ? iY[q] - By : si * toAx + ci * toAy;
        const double rcx = JAtC ? jX[q] - Bx : cj * toCx - sj * toCy;
        const double rcy = JAtC ? jY[q] - By : sj * toCx + cj * toCy;
        const double det = rax * rcy - ray * rcx;
        failed[q] += std::abs(det * invL1L2) > kClosedFormSingularSine ? 0.0 : 1.0;
        double wix = eiX[q], wiy = eiY[q], wim = eiM[q];
        double wjx = ejX[q], wjy = ejY[q], wjm = ejM[q];
        addMass(weightI, ci, si, iAx[q], iAy[q], iW[q], iAl[q], wix, wiy, wim);
        addMass(weightJ, cj, sj, jAx[q], jAy[q], jW[q], jAl[q], wjx, wjy, wjm);
        const double Fx = wix + wjx, Fy = wiy + wjy;
        // Moments about B: of i (fA and W_i), of j (fC = −F − fA and W_j).
        const double p = -(wim + ((iX[q] - Bx) * wiy - (iY[q] - By) * wix));
        const double m = (wjm + ((jX[q] - Bx) * wjy - (jY[q] - By) * wjx)) - (rcx * Fy - rcy * Fx);
        const double ax = (p * rcx - m * rax) / det, ay = (p * rcy - m * ray) / det;  // on i from a
        const double bx = -wix - ax, by = -wiy - ay;                                  // on i from j
        const double cx = -Fx - ax, cy = -Fy - ay;                                    // on j from c
        fAx[q] = signA * ax;
        fAy[q] = signA * ay;
        fBx[q] = signB * bx;
        fBy[q] = signB * by;
        fCx[q] = signC * cx;
        fCy[q] = signC * cy;
        // i pushes on a at A with −fA, j on c at C with −fC (ground: its arrays, which no step reads)
        eaX[q] -= ax;
        eaY[q] -= ay;
        eaM[q] -= ((Bx + rax) - aX[q]) * ay - ((By + ray) - aY[q]) * ax;
        ecX[q] -= cx;
        ecY[q] -= cy;
        ecM[q] -= ((Bx + rcx) - cX[q]) * cy - ((By + rcy) - cY[q]) * cx;
    }
}

}  // namespace

void forwardBlock(const BlockProgram& program, const BlockArrays& arrays, std::size_t n)
{
    for (const BlockStep& step : program.forward) {
        if (const patterns::CrankTerms* t = step.crank)
            withFlags([&](auto onGround, auto originAtPin) { crankForward<onGround, originAtPin>(*t, arrays, n); },
                      t->known == 0, t->originAtPin);
        else {
            const patterns::RRRTerms& r = *step.rrr;
            withFlags([&](auto aGround, auto cGround, auto iAtA,
                          auto jAtC) { rrrForward<aGround, cGround, iAtA, jAtC>(r, arrays, n); },
                      r.a == 0, r.c == 0, r.iOriginAtA, r.jOriginAtC);
        }
    }
}

void backwardBlock(const BlockProgram& program, const BlockArrays& arrays, std::size_t n)
{
    for (const BlockStep& step : program.backward) {
        if (const patterns::CrankTerms* t = step.crank)
            withFlags([&](auto originAtPin) { crankBackward<originAtPin>(*t, arrays, n); }, t->originAtPin);
        else {
            const patterns::RRRTerms& r = *step.rrr;
            withFlags([&](auto iAtA, auto jAtC) { rrrBackward<iAtA, jAtC>(r, arrays, n); }, r.iOriginAtA, r.jOriginAtC);
        }
    }
}

}  // namespace dyad::detail
