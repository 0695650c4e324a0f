# The service and PostgreSQL. Secrets come from the environment or a .env file beside this file:
#   POSTGRES_PASSWORD=... PHYSMEM_ADMIN_KEY=... docker compose up --build
# Two replicas on the one database: docker compose up --build --scale physmem=2
# (each publishes one port of PHYSMEM_PUBLISH_PORTS).
services:
  postgres:
    image: postgres:16
    environment:
      POSTGRES_USER: physmem
      # URL-safe characters only: it goes into PHYSMEM_DATABASE_URL below as it is.
      POSTGRES_PASSWORD: ${POSTGRES_PASSWORD:?set POSTGRES_PASSWORD}
      POSTGRES_DB: physmem
    volumes:
      - pgdata:/var/lib/postgresql/data
    healthcheck:
      test: ["CMD-SHELL", "pg_isready -U physmem -d physmem"]
      interval: 5s
      timeout: 3s
      retries: 10

  physmem:
    build: .
    depends_on:
      postgres:
        condition: service_healthy
    environment:
      PHYSMEM_DATABASE_URL: postgresql+psycopg://physmem:${POSTGRES_PASSWORD}@postgres:5432/physmem
      PHYSMEM_ADMIN_KEY: ${PHYSMEM_ADMIN_KEY:?set PHYSMEM_ADMIN_KEY}
      PHYSMEM_LOG_FORMAT: ${PHYSMEM_LOG_FORMAT:-text}
    volumes:
      - physmem-data:/data
    ports:
      # Every interface by default, so robots on other hosts reach it; 127.0.0.1 keeps it local.
      - "${PHYSMEM_PUBLISH_ADDRESS:-0.0.0.0}:${PHYSMEM_PUBLISH_PORTS:-8000-8001}:8000"
    healthcheck:
      test: ["CMD", "python", "-c",
             "import urllib.request; urllib.request.urlopen('http://127.0.0.1:8000/readyz')"]
      interval: 10s
      timeout: 3s
      retries: 5
    restart: unless-stopped

volumes:
  pgdata:
  physmem-data:
