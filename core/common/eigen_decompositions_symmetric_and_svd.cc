// The shared instantiations declared in eigen_decompositions.h (one group
// per file so that the groups compile in parallel).
#include "core/common/eigen_decompositions.h"

BALANCE_ID_EIGEN_SYMMETRIC_AND_SVD()
