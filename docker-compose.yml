# The service and PostgreSQL. Set PHYSMEM_ADMIN_KEY in the environment or a .env file:
#   PHYSMEM_ADMIN_KEY=choose-a-long-secret docker compose up --build
services:
  postgres:
    image: postgres:16
    environment:
      POSTGRES_USER: physmem
      POSTGRES_PASSWORD: physmem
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
      PHYSMEM_DATABASE_URL: postgresql+psycopg://physmem:physmem@postgres:5432/physmem
      PHYSMEM_ADMIN_KEY: ${PHYSMEM_ADMIN_KEY:?set PHYSMEM_ADMIN_KEY}
    ports:
      - "127.0.0.1:8000:8000"
    healthcheck:
      test: ["CMD", "python", "-c",
             "import urllib.request; urllib.request.urlopen('http://127.0.0.1:8000/readyz')"]
      interval: 10s
      timeout: 3s
      retries: 5
    restart: unless-stopped

volumes:
  pgdata:
