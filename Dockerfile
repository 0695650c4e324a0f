FROM python:3.11-slim
WORKDIR /app
COPY clients ./clients
COPY pyproject.toml README.md alembic.ini ./
COPY service ./service
COPY migrations ./migrations
RUN pip install --no-cache-dir ./clients ".[postgres]"
ENV PHYSMEM_DATA_DIR=/data
VOLUME /data
EXPOSE 8000
HEALTHCHECK --interval=10s --timeout=3s --retries=5 \
  CMD python -c "import urllib.request; urllib.request.urlopen('http://127.0.0.1:8000/readyz')"
CMD ["physmem", "serve", "--host", "0.0.0.0", "--port", "8000"]
