<?xml version="1.0" encoding="UTF-8"?>
<!-- The Java driver for Apache Commons Math and Apache Commons Geometry (verify/drivers/java):
     `mvn package` builds target/commons-math-driver.jar, and target/lib/ holds the libraries'
     jars (copied from the local Maven repository: commons-math3, commons-geometry-euclidean and
     what it depends on, commons-geometry-core and commons-numbers-core/arrays/angle/quaternion
     at the versions commons-geometry-euclidean's own pom fixes), named in the driver jar's
     manifest Class-Path. Every version is
     pinned here: the library and each build plugin, so the build does not depend on Maven's
     defaults. -->
<project xmlns="http://maven.apache.org/POM/4.0.0"
         xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
         xsi:schemaLocation="http://maven.apache.org/POM/4.0.0 http://maven.apache.org/xsd/maven-4.0.0.xsd">
  <modelVersion>4.0.0</modelVersion>
  <groupId>org.lieverify</groupId>
  <artifactId>commons-math-driver</artifactId>
  <version>1</version>
  <packaging>jar</packaging>

  <properties>
    <commons-math3.version>3.6.1</commons-math3.version>
    <commons-geometry.version>1.0</commons-geometry.version>
    <maven.compiler.release>17</maven.compiler.release>
    <project.build.sourceEncoding>UTF-8</project.build.sourceEncoding>
    <project.build.outputTimestamp>2000-01-01T00:00:00Z</project.build.outputTimestamp>
  </properties>

  <dependencies>
    <dependency>
      <groupId>org.apache.commons</groupId>
      <artifactId>commons-math3</artifactId>
      <version>${commons-math3.version}</version>
    </dependency>
    <dependency>
      <groupId>org.apache.commons</groupId>
      <artifactId>commons-geometry-euclidean</artifactId>
      <version>${commons-geometry.version}</version>
    </dependency>
  </dependencies>

  <build>
    <finalName>commons-math-driver</finalName>
    <plugins>
      <plugin>
        <artifactId>maven-resources-plugin</artifactId>
        <version>3.3.1</version>
      </plugin>
      <plugin>
        <artifactId>maven-compiler-plugin</artifactId>
        <version>3.11.0</version>
        <configuration>
          <compilerArgs><arg>-Xlint:all</arg></compilerArgs>
        </configuration>
      </plugin>
      <plugin>
        <artifactId>maven-surefire-plugin</artifactId>
        <version>3.1.2</version>
        <configuration><skip>true</skip></configuration>
      </plugin>
      <plugin>
        <artifactId>maven-dependency-plugin</artifactId>
        <version>3.6.0</version>
        <executions>
          <execution>
            <id>copy-library</id>
            <phase>package</phase>
            <goals><goal>copy-dependencies</goal></goals>
            <configuration>
              <outputDirectory>${project.build.directory}/lib</outputDirectory>
              <includeScope>runtime</includeScope>
            </configuration>
          </execution>
        </executions>
      </plugin>
      <plugin>
        <artifactId>maven-jar-plugin</artifactId>
        <version>3.3.0</version>
        <configuration>
          <archive>
            <manifest>
              <mainClass>org.lieverify.driver.Driver</mainClass>
              <addClasspath>true</addClasspath>
              <classpathPrefix>lib/</classpathPrefix>
            </manifest>
          </archive>
        </configuration>
      </plugin>
    </plugins>
  </build>
</project>
