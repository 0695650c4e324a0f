FROM python:3.11-slim
WORKDIR /app
RUN useradd --system --uid 10001 --home-dir /app --shell /usr/sbin/nologin physmem \
    && mkdir /data && chown physmem /data
# Every third-party package pinned and hashed (bash scripts/lock.sh writes the lock from
# pyproject.toml's dependencies and postgres extra), in a layer of its own that a code change
# leaves cached; then the two packages of this repository, built with the locked setuptools and
# taking nothing more from the index, and pip check that nothing they need is missing.
COPY requirements.lock ./
RUN pip install --no-cache-dir --require-hashes -r requirements.lock
COPY clients ./clients
COPY pyproject.toml README.md alembic.ini ./
COPY service ./service
COPY migrations ./migrations
COPY sim_harness ./sim_harness
RUN pip install --no-cache-dir --no-deps --no-build-isolation ./clients . \
    && pip check
# /data holds the SQLite default and stored keyframes: mount a named volume there
# (docker-compose.yml does), shared by every replica of one database.
ENV PHYSMEM_DATA_DIR=/data \
    PHYSMEM_HOST=0.0.0.0 \
    PHYSMEM_PORT=8000
USER physmem
EXPOSE 8000
HEALTHCHECK --interval=10s --timeout=3s --retries=5 \
  CMD python -c "import os, urllib.request; urllib.request.urlopen('http://127.0.0.1:' + os.environ['PHYSMEM_PORT'] + '/readyz')"
CMD ["physmem", "serve"]
