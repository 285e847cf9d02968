// The model is header-only templates (model.hpp) so the float filter inlines it. This unit
// instantiates both precisions once, so that any compile error shows up with the library.
#include "jumptrack/core/model.hpp"

namespace jt::model {
template QuatPropagation<float> propagate_quat<float>(const Vec4<float>&, const Vec3<float>&, float,
                                                      ModelVariant);
template QuatPropagation<double> propagate_quat<double>(const Vec4<double>&, const Vec3<double>&,
                                                        double, ModelVariant);
template StateMat<double> J_f_x<double>(const StateVec<double>&, double, ModelVariant,
                                        const ProcessNoise&);
template StateMat<double> process_noise<double>(const StateVec<double>&, double,
                                                const ProcessNoise&);
template Eigen::Matrix<double, 3, state::kSize> J_haccel_x<double>(const StateVec<double>&, double,
                                                                   ModelVariant);
}  // namespace jt::model
