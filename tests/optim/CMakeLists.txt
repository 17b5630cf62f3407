# tests/optim
