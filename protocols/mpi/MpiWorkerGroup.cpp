#include "protocols/mpi/MpiWorkerGroup.hpp"

#include <mpi.h>

namespace grains {

MpiWorkerGroup::MpiWorkerGroup(int* argc, char*** argv) {
    MPI_Init(argc, argv);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

MpiWorkerGroup::~MpiWorkerGroup() {
    MPI_Finalize();
}

void MpiWorkerGroup::barrier() const {
    MPI_Barrier(MPI_COMM_WORLD);
}

bool MpiWorkerGroup::allSucceeded(bool ok) const {
    int mine = ok ? 1 : 0, all = 0;
    MPI_Allreduce(&mine, &all, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
    return all == 1;
}

}  // namespace grains
