import numerics  # noqa: F401  (first: pins the floating-point kernels before numpy loads)
