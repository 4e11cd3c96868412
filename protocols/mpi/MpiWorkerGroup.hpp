#pragma once
// The ranks of MPI_COMM_WORLD as a WorkerGroup. Built only into the `grains-mpi` binary,
// so the engine library and `grains` stay free of MPI.
#include "protocols/WorkerGroup.hpp"

namespace grains {

class MpiWorkerGroup final : public WorkerGroup {
  public:
    MpiWorkerGroup(int* argc, char*** argv);  // MPI_Init
    ~MpiWorkerGroup() override;               // MPI_Finalize
    MpiWorkerGroup(const MpiWorkerGroup&) = delete;
    MpiWorkerGroup& operator=(const MpiWorkerGroup&) = delete;

    int rank() const override { return rank_; }
    int size() const override { return size_; }
    void barrier() const override;
    bool allSucceeded(bool ok) const override;

  private:
    int rank_ = 0, size_ = 1;
};

}  // namespace grains
