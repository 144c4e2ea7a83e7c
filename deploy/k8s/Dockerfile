# The riskstl CLI as a small image for deploy/k8s/riskstl-indexed-job.yaml.
#   docker build -f deploy/k8s/Dockerfile -t riskstl:0.1.0 .
FROM rust:1-bookworm AS build
WORKDIR /src
COPY . .
RUN cargo build --release --bin riskstl

FROM debian:bookworm-slim
COPY --from=build /src/target/release/riskstl /usr/local/bin/riskstl
ENTRYPOINT []
CMD ["riskstl", "--help"]
